#pragma once
/// \file rayprobe.hpp
/// The core layer in one include: counters, hooks, census, clocks and timers, decorators, the
/// probe with its drivers (in-process and for a renderer process), the minimum test output with
/// its reports and the comparison of two RSAs. Standard library only.

#include "method/compare.hpp"
#include "method/consistency.hpp"
#include "method/figure.hpp"
#include "method/ideal_pool.hpp"
#include "method/measure.hpp"
#include "method/minimum_test_output.hpp"
#include "method/performance_model.hpp"
#include "method/process.hpp"
#include "method/protocol.hpp"
#include "method/recording_file.hpp"
#include "method/report.hpp"
#include "probe/census.hpp"
#include "probe/clock.hpp"
#include "probe/config.hpp"
#include "probe/counters.hpp"
#include "probe/decorators.hpp"
#include "probe/error.hpp"
#include "probe/hooks.hpp"
#include "probe/probe.hpp"
#include "probe/recording.hpp"
#include "probe/timer.hpp"
