#pragma once
/// \file tp/work_units.hpp
/// The thread pool of the testing procedures and the builds: work units, each done by one
/// thread; the first exception thrown in a unit stops the others (they finish the unit they are
/// in at its next check) and is rethrown to the caller.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "../probe/clock.hpp"
#include "progress.hpp"

namespace rayprobe::tp {

/// Threads to use for a request (0: the hardware's count), at most `units` and at least 1.
inline unsigned thread_count(unsigned requested, std::size_t units) {
  unsigned n = requested ? requested : std::max(1u, std::thread::hardware_concurrency());
  if (units < n) n = static_cast<unsigned>(std::max<std::size_t>(units, 1));
  return n;
}

/// Runs work(unit, stop) for every unit in [0, units) on `threads` threads (0: hardware count).
/// work should return early when `stop` becomes true. The first exception is rethrown here after
/// every thread has ended; progress is called after each finished unit, under a lock. Returns the
/// CPU seconds of the threads it started (each thread's own CPU clock; the calling thread, which
/// works too, is not in it: its caller times it), so a run's work is its CPU time summed over
/// every thread that did it.
template <class Work>
double run_units(std::size_t units, unsigned threads, const progress_fn& progress, Work&& work) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::exception_ptr failure;
  std::mutex m;  // guards failure, done and progress calls
  std::size_t done = 0;
  auto loop = [&] {
    for (;;) {
      if (stop.load(std::memory_order_relaxed)) return;
      const std::size_t u = next.fetch_add(1);
      if (u >= units) return;
      try {
        work(u, static_cast<const std::atomic<bool>&>(stop));
        if (stop.load(std::memory_order_relaxed)) return;
        std::lock_guard<std::mutex> lock(m);
        ++done;
        if (progress) progress(done, units);
      } catch (...) {  // from the work or the progress callback
        std::lock_guard<std::mutex> lock(m);
        if (!failure) failure = std::current_exception();
        stop.store(true);
        return;
      }
    }
  };
  const unsigned n = thread_count(threads, units);
  std::atomic<std::uint64_t> pool_ticks{0};  // CPU clock ticks of the started threads
  if (n <= 1) {
    loop();
  } else {
    auto timed_loop = [&] {
      const std::uint64_t t0 = thread_cpu_clock::now();
      loop();
      pool_ticks.fetch_add(thread_cpu_clock::now() - t0, std::memory_order_relaxed);
    };
    std::vector<std::thread> pool;
    pool.reserve(n - 1);
    try {
      for (unsigned i = 1; i < n; ++i) pool.emplace_back(timed_loop);
    } catch (...) {
      stop.store(true);
      for (std::thread& t : pool) t.join();
      throw;
    }
    loop();
    for (std::thread& t : pool) t.join();
  }
  if (failure) std::rethrow_exception(failure);
  return static_cast<double>(pool_ticks.load()) * thread_cpu_clock::seconds_per_tick();
}

}  // namespace rayprobe::tp
