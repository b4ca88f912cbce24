#pragma once
/// \file probe/retime.hpp
/// The batch estimator's re-timing, for any kept tests: the tests a replay made, kept per work
/// unit, are made again in tight loops and timed in CPU time — a preemption of a shared machine
/// is not the tests' cost — on as many threads at once as the replay ran on, each over a share of
/// the units, their CPU times summed (the time base of a run on several threads).

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include "clock.hpp"

namespace rayprobe {

/// CPU seconds of one pass over units [u0, u1) of `units` by `test(item)` (which returns
/// something convertible to an integer, kept so the tests are not optimised away): the fastest of
/// three passes (cache warm: the estimator's documented bias), each repeating until 1 ms of this
/// thread's CPU time has passed, so the clock's read cost (a system call) stays below 0.2%.
template <class Units, class Test>
double fastest_pass(const Units& units, std::size_t u0, std::size_t u1, Test&& test) {
  std::uint64_t n = 0;
  for (std::size_t u = u0; u < u1; ++u) n += units[u].size();
  if (n == 0) return 0;
  double best = 0;
  for (int pass = 0; pass < 3; ++pass) {
    std::uint64_t sink = 0, rounds = 0;
    const std::uint64_t t0 = thread_cpu_clock::now();
    std::uint64_t t1 = t0;
    do {
      for (std::size_t u = u0; u < u1; ++u)
        for (const auto& item : units[u]) sink += static_cast<std::uint64_t>(test(item));
      ++rounds;
      t1 = thread_cpu_clock::now();
    } while (t1 - t0 < 1000000);
    const double s = static_cast<double>(t1 - t0) * thread_cpu_clock::seconds_per_tick() /
                         static_cast<double>(rounds) +
                     0.0 * static_cast<double>(sink);
    if (pass == 0 || s < best) best = s;
  }
  return best;
}

/// The CPU seconds of every kept test of `units` (a vector of per-unit vectors), re-timed by
/// fastest_pass on `threads` threads at once over shares of about equal numbers of tests, summed.
template <class Units, class Test>
double retime_kept(const Units& units, unsigned threads, Test&& test) {
  std::uint64_t n = 0;
  for (const auto& unit : units) n += unit.size();
  if (n == 0) return 0;
  const std::uint64_t shares = std::min<std::uint64_t>(std::max(1u, threads), n);
  std::vector<std::size_t> cut{0};  // unit ranges of about equal numbers of tests
  std::uint64_t seen = 0;
  for (std::size_t u = 0; u < units.size(); ++u) {
    seen += units[u].size();
    if (seen * shares >= cut.size() * n && cut.size() < shares) cut.push_back(u + 1);
  }
  cut.push_back(units.size());
  const std::size_t k = cut.size() - 1;
  std::vector<double> secs(k, 0.0);
  if (k == 1) {
    secs[0] = fastest_pass(units, 0, units.size(), test);
  } else {
    std::atomic<std::size_t> ready{0};
    auto share = [&](std::size_t i) {
      ready.fetch_add(1);
      while (ready.load() < k) std::this_thread::yield();  // start together
      secs[i] = fastest_pass(units, cut[i], cut[i + 1], test);
    };
    std::vector<std::thread> pool;
    for (std::size_t i = 1; i < k; ++i) pool.emplace_back(share, i);
    share(0);
    for (std::thread& t : pool) t.join();
  }
  double sum = 0;
  for (double x : secs) sum += x;
  return sum;
}

/// Seconds of one failing test (the cost model's C_fail): each kept test (an item with an `id`)
/// paired with another of the `objects` objects, chosen by a hash of its position, the pairs that
/// `misses(other, item)` keep (at most 200 000), re-timed by `test(other, item)` as fastest_pass
/// does; 0 with fewer than two objects or no such pair.
template <class Units, class Misses, class Test>
double failing_test_seconds(const Units& units, std::size_t objects, Misses&& misses, Test&& test) {
  if (objects < 2) return 0;
  using item = std::decay_t<decltype(*std::begin(units[0]))>;
  std::vector<std::vector<std::pair<std::uint32_t, const item*>>> pairs(1);
  std::uint64_t k = 0;
  for (const auto& unit : units)
    for (const item& t : unit) {
      if (pairs[0].size() >= 200000) break;
      const auto other = static_cast<std::uint32_t>(
          (static_cast<std::uint64_t>(t.id) + 1 + (k++ * 2654435761ull) % (objects - 1)) % objects);
      if (misses(other, t)) pairs[0].emplace_back(other, &t);
    }
  if (pairs[0].empty()) return 0;
  const double s =
      fastest_pass(pairs, 0, 1, [&](const auto& p) { return test(p.first, *p.second); });
  return s / static_cast<double>(pairs[0].size());
}

}  // namespace rayprobe
