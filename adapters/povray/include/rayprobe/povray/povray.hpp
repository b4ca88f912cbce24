#pragma once
/// \file povray/povray.hpp
/// The POV-Ray adapter: hooks for POV-Ray-style tracers (top-level objects with their own
/// intersection routines, a bounding hierarchy built once, a priority-queue or BSP traversal) on
/// the core's probe and process run: counts, census, build time, and record/replay of the
/// closest-hit top-level object, one process per run under `rayprobe measure`.

#include "hooks.hpp"
#include "query.hpp"
#include "session.hpp"
