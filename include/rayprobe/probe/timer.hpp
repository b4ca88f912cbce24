#pragma once
/// \file probe/timer.hpp
/// Timers over the clocks of clock.hpp: a stopwatch, a scoped timer adding to an accumulator, and
/// a sampling timer that times every k-th call and scales up, with the variance of its estimate.

#include <cmath>
#include <cstdint>
#include <type_traits>
#include <utility>

#include "clock.hpp"
#include "error.hpp"

namespace rayprobe {

/// Measures the time since construction or the last restart().
template <class Clock = steady_clock>
class stopwatch {
 public:
  stopwatch() : start_(Clock::now()) {}
  void restart() { start_ = Clock::now(); }
  /// Ticks since the start.
  std::uint64_t ticks() const { return Clock::now() - start_; }
  /// Seconds since the start.
  double seconds() const { return static_cast<double>(ticks()) * Clock::seconds_per_tick(); }

 private:
  std::uint64_t start_;
};

/// Adds the ticks of its lifetime to an accumulator.
template <class Clock = cycle_clock>
class scoped_timer {
 public:
  explicit scoped_timer(std::uint64_t& sink) : sink_(sink), start_(Clock::now()) {}
  ~scoped_timer() { sink_ += Clock::now() - start_; }
  scoped_timer(const scoped_timer&) = delete;
  scoped_timer& operator=(const scoped_timer&) = delete;

 private:
  std::uint64_t& sink_;
  std::uint64_t start_;
};

/// An estimate of a total time with its standard error.
struct time_estimate {
  double seconds = 0;         ///< estimated total
  double std_error = 0;       ///< standard error of the estimate (0 when every call was timed)
  std::uint64_t calls = 0;    ///< calls made
  std::uint64_t sampled = 0;  ///< calls timed
  /// Standard error relative to the estimate (0 when the estimate is 0).
  double relative_error() const { return seconds > 0 ? std_error / seconds : 0.0; }
};

/// Times every k-th call of the callables it runs and estimates the total of all calls as
/// calls · mean(sampled), with the variance of a sample of `sampled` out of `calls`
/// (finite-population corrected). k = 1 times every call. Not thread-safe: one per thread.
template <class Clock = cycle_clock>
class sampling_timer {
 public:
  explicit sampling_timer(std::uint64_t every = 16) : every_(every) {
    if (every == 0) RAYPROBE_THROW(usage_error("rayprobe.timer", "sampling period must be >= 1"));
  }

  /// Calls f(args...), timing it if this is a sampled call; returns what f returns.
  template <class F, class... A>
  decltype(auto) operator()(F&& f, A&&... args) {
    if (++countdown_ < every_) {
      ++calls_;
      return std::forward<F>(f)(std::forward<A>(args)...);
    }
    countdown_ = 0;
    ++calls_;
    ++sampled_;
    const std::uint64_t t0 = Clock::now();
    if constexpr (std::is_void_v<std::invoke_result_t<F, A...>>) {
      std::forward<F>(f)(std::forward<A>(args)...);
      record(Clock::now() - t0);
    } else {
      decltype(auto) r = std::forward<F>(f)(std::forward<A>(args)...);
      record(Clock::now() - t0);
      return r;
    }
  }

  /// Adds one sampled duration in ticks (for callers that time themselves).
  void record(std::uint64_t ticks) {
    const double x = static_cast<double>(ticks);
    sum_ += x;
    sum_sq_ += x * x;
  }

  /// The estimated total over all calls so far.
  time_estimate estimate() const {
    time_estimate e;
    e.calls = calls_;
    e.sampled = sampled_;
    if (sampled_ == 0) return e;
    const double spt = Clock::seconds_per_tick();
    const double m = static_cast<double>(sampled_), n = static_cast<double>(calls_);
    const double mean = sum_ / m;
    e.seconds = n * mean * spt;
    if (sampled_ > 1 && sampled_ < calls_) {
      const double var = std::max(0.0, (sum_sq_ - m * mean * mean) / (m - 1));
      e.std_error = n * std::sqrt(var / m * (1.0 - m / n)) * spt;
    }
    return e;
  }
  /// Clears all counts and sums.
  void reset() { *this = sampling_timer(every_); }
  /// The sampling period k.
  std::uint64_t period() const { return every_; }

 private:
  std::uint64_t every_;
  std::uint64_t countdown_ = 0;
  std::uint64_t calls_ = 0, sampled_ = 0;
  double sum_ = 0, sum_sq_ = 0;
};

}  // namespace rayprobe
