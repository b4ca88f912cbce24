#pragma once
/// \file probe/clock.hpp
/// Clocks for the Y subset: a steady wall clock, the calling thread's and the process's CPU
/// clocks, and a cycle counter calibrated against the steady clock (falling back to the steady
/// clock where the CPU has none); each with its measured cost per read.
///
/// A clock is a type with `static std::uint64_t now()`, `static double seconds_per_tick()` and
/// `static const char* name()`.

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "config.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <x86intrin.h>
#define RAYPROBE_HAS_CYCLE_COUNTER 1
#elif defined(__aarch64__)
#define RAYPROBE_HAS_CYCLE_COUNTER 1
#else
#define RAYPROBE_HAS_CYCLE_COUNTER 0
#endif

#if defined(__unix__) || defined(__APPLE__)
#include <time.h>
#define RAYPROBE_HAS_THREAD_CPU_CLOCK 1
#else
#define RAYPROBE_HAS_THREAD_CPU_CLOCK 0
#endif

namespace rayprobe {

/// Wall time from std::chrono::steady_clock, in nanoseconds.
struct steady_clock {
  static std::uint64_t now() {
    return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                          std::chrono::steady_clock::now().time_since_epoch())
                                          .count());
  }
  static double seconds_per_tick() { return 1e-9; }
  static const char* name() { return "steady"; }
};

namespace detail {
/// A POSIX CPU clock in nanoseconds; the steady clock where the platform has none.
#if RAYPROBE_HAS_THREAD_CPU_CLOCK
template <clockid_t Id>
#else
template <int Id>
#endif
struct posix_cpu_clock {
  static std::uint64_t now() {
#if RAYPROBE_HAS_THREAD_CPU_CLOCK
    timespec ts;
    if (clock_gettime(Id, &ts) == 0)
      return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ull +
             static_cast<std::uint64_t>(ts.tv_nsec);
#endif
    return steady_clock::now();
  }
  static double seconds_per_tick() { return 1e-9; }
  static bool native() { return RAYPROBE_HAS_THREAD_CPU_CLOCK != 0; }
};
}  // namespace detail

#if RAYPROBE_HAS_THREAD_CPU_CLOCK
#define RAYPROBE_DETAIL_CPU_CLOCK(posix, fallback) posix
#else
#define RAYPROBE_DETAIL_CPU_CLOCK(posix, fallback) fallback
#endif

/// CPU time of the calling thread in nanoseconds (POSIX CLOCK_THREAD_CPUTIME_ID); the steady clock
/// where the platform has no such clock (native() is then false).
struct thread_cpu_clock
    : detail::posix_cpu_clock<RAYPROBE_DETAIL_CPU_CLOCK(CLOCK_THREAD_CPUTIME_ID, 0)> {
  static const char* name() { return "thread-cpu"; }
};

/// CPU time of the whole process in nanoseconds, summed over its threads (POSIX
/// CLOCK_PROCESS_CPUTIME_ID): the work of a phase whose threads the caller does not own (a
/// library's build with a thread pool of its own); the steady clock where the platform has none.
struct process_cpu_clock
    : detail::posix_cpu_clock<RAYPROBE_DETAIL_CPU_CLOCK(CLOCK_PROCESS_CPUTIME_ID, 1)> {
  static const char* name() { return "process-cpu"; }
};
#undef RAYPROBE_DETAIL_CPU_CLOCK

namespace detail {
inline std::uint64_t raw_cycles() {
#if defined(__x86_64__) || defined(__i386__)
  return __rdtsc();
#elif defined(__aarch64__)
  std::uint64_t v;
  asm volatile("mrs %0, cntvct_el0" : "=r"(v));
  return v;
#else
  return steady_clock::now();
#endif
}

/// Whether the cycle counter ticks at a constant rate on every core: on Linux the `constant_tsc`
/// and `nonstop_tsc` flags of /proc/cpuinfo; the aarch64 generic timer always does.
inline bool cycle_counter_usable() {
#if defined(__x86_64__) || defined(__i386__)
  std::ifstream f("/proc/cpuinfo");
  if (!f) return true;  // not Linux: assume a modern x86-64 with an invariant TSC
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("flags", 0) == 0)
      return line.find(" constant_tsc") != std::string::npos &&
             line.find(" nonstop_tsc") != std::string::npos;
  return false;
#elif defined(__aarch64__)
  return true;
#else
  return false;
#endif
}

struct cycle_calibration {
  bool native;
  double seconds_per_tick;
};

/// Measures the cycle counter's rate against the steady clock over about 20 ms. Each cycle read
/// lies between two steady reads, so a preemption next to it widens that bracket instead of
/// skewing the rate; the round with the narrowest brackets counts (more rounds, up to 10, while
/// the brackets are wider than 0.1% of the interval).
inline cycle_calibration calibrate_cycles() {
  if (!RAYPROBE_HAS_CYCLE_COUNTER || !cycle_counter_usable()) return {false, 1e-9};
  double best = 0;
  std::uint64_t narrowest = 0;
  for (int round = 0; round < 10 && (round < 3 || narrowest > 7000); ++round) {
    const std::uint64_t w0a = steady_clock::now(), c0 = raw_cycles(), w0b = steady_clock::now();
    std::uint64_t w1a;
    do w1a = steady_clock::now();
    while (w1a - w0b < 7000000);
    const std::uint64_t c1 = raw_cycles(), w1b = steady_clock::now();
    const std::uint64_t width = (w0b - w0a) + (w1b - w1a);
    const double wall = (static_cast<double>(w1a - w0b) + 0.5 * static_cast<double>(width)) * 1e-9;
    if (round == 0 || width < narrowest) {
      narrowest = width;
      best = wall / static_cast<double>(c1 - c0);
    }
  }
  return {true, best};
}

inline const cycle_calibration& cycle_rate() {
  static const cycle_calibration c = calibrate_cycles();
  return c;
}
}  // namespace detail

/// The CPU's cycle counter (x86 TSC, aarch64 virtual counter) where it ticks at a constant rate,
/// calibrated once against steady_clock; otherwise the steady clock itself (native() false).
struct cycle_clock {
  static std::uint64_t now() {
    return RAYPROBE_LIKELY(detail::cycle_rate().native) ? detail::raw_cycles()
                                                        : steady_clock::now();
  }
  static double seconds_per_tick() { return detail::cycle_rate().seconds_per_tick; }
  static const char* name() { return native() ? "cycles" : "steady"; }
  static bool native() { return detail::cycle_rate().native; }
};

/// The median cost, in cycle_clock ticks, of a pair of back-to-back cycle_clock reads: what a
/// per-call timer's interval holds besides the call it times (measured once, 20001 pairs).
inline double cycle_pair_ticks() {
  static const double v = [] {
    std::vector<std::uint64_t> d;
    d.reserve(20001);
    for (int i = 0; i < 20001; ++i) {
      const std::uint64_t t0 = cycle_clock::now();
      const std::uint64_t t1 = cycle_clock::now();
      d.push_back(t1 - t0);
    }
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    return static_cast<double>(d[d.size() / 2]);
  }();
  return v;
}

/// Cost of one read of a clock, from `batches` batches of `reads` back-to-back reads.
struct clock_overhead {
  double min_seconds = 0;         ///< cheapest batch, per read
  double median_seconds = 0;      ///< median batch, per read
  double resolution_seconds = 0;  ///< smallest non-zero difference seen between two reads
};

/// Measures the cost per read and the resolution of Clock.
template <class Clock>
clock_overhead measure_overhead(int batches = 31, int reads = 1000) {
  std::vector<double> per_read;
  per_read.reserve(static_cast<std::size_t>(batches));
  std::uint64_t finest = ~std::uint64_t{0};
  for (int b = 0; b < batches; ++b) {
    const std::uint64_t t0 = Clock::now();
    std::uint64_t prev = t0, sink = 0;
    for (int i = 0; i < reads; ++i) {
      const std::uint64_t t = Clock::now();
      if (t > prev) finest = std::min(finest, t - prev);
      sink += t;
      prev = t;
    }
    const std::uint64_t t1 = Clock::now();
    per_read.push_back(static_cast<double>(t1 - t0) * Clock::seconds_per_tick() / (reads + 1) +
                       0.0 * static_cast<double>(sink));
  }
  std::sort(per_read.begin(), per_read.end());
  clock_overhead o;
  o.min_seconds = per_read.front();
  o.median_seconds = per_read[per_read.size() / 2];
  o.resolution_seconds =
      finest == ~std::uint64_t{0} ? 0.0 : static_cast<double>(finest) * Clock::seconds_per_tick();
  return o;
}

}  // namespace rayprobe
