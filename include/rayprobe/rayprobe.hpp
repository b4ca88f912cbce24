#pragma once
/// \file rayprobe.hpp
/// The core layer in one include: counters, hooks, census, clocks and timers, decorators, the
/// probe with its drivers (in-process and for a renderer process), the minimum test output with
/// its reports and the comparison of two RSAs. Standard library only.

#include "census.hpp"
#include "clock.hpp"
#include "compare.hpp"
#include "config.hpp"
#include "consistency.hpp"
#include "counters.hpp"
#include "decorators.hpp"
#include "error.hpp"
#include "figure.hpp"
#include "hooks.hpp"
#include "ideal_pool.hpp"
#include "measure.hpp"
#include "minimum_test_output.hpp"
#include "performance_model.hpp"
#include "probe.hpp"
#include "process.hpp"
#include "protocol.hpp"
#include "recording.hpp"
#include "recording_file.hpp"
#include "report.hpp"
#include "timer.hpp"
