#include <catch2/catch.hpp>
#include <rayprobe/method/protocol.hpp>
#include <rayprobe/probe/counters.hpp>
#include <rayprobe/probe/hooks.hpp>
#include <rayprobe/probe/test_timing_counts.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

using rayprobe::counter;
using rayprobe::query_kind;

namespace {

// A deterministic work item: query i takes (i % 7) steps, of which (i % 3) elementary and
// (i % 2 && i % 3) one empty, and (i % 5) tests of which the first succeeds when i % 4 == 0.
void do_query(std::uint64_t i) {
  const auto kind = static_cast<query_kind>(i % rayprobe::query_kind_count);
  RAYPROBE_QUERY_BEGIN(kind);
  const std::uint64_t steps = i % 7, elem = std::min<std::uint64_t>(steps, i % 3);
  const bool empty = elem > 0 && (i % 2) != 0;
  for (std::uint64_t s = 0; s < steps - elem; ++s) RAYPROBE_STEP_GENERIC();
  for (std::uint64_t s = 0; s < elem; ++s) RAYPROBE_STEP_LEAF(empty && s == 0 ? 0 : 2);
  for (std::uint64_t t = 0; t < i % 5; ++t) RAYPROBE_TEST(t == 0 && i % 4 == 0);
  RAYPROBE_QUERY_END(i % 4 == 0 && i % 5 != 0);
}

rayprobe::counts run_on_threads(unsigned threads, std::uint64_t n) {
  rayprobe::counts_since window;
  std::atomic<std::uint64_t> next{0};
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t)
    pool.emplace_back([&] {
      for (std::uint64_t i; (i = next.fetch_add(1)) < n;) do_query(i);
    });
  for (auto& th : pool) th.join();
  return window.elapsed();
}

rayprobe::counts expected(std::uint64_t n) {
  rayprobe::counts c;
  for (std::uint64_t i = 0; i < n; ++i) {
    const auto kind = static_cast<query_kind>(i % rayprobe::query_kind_count);
    c[rayprobe::issued_counter(kind)] += 1;
    c[rayprobe::hit_counter(kind)] += (i % 4 == 0 && i % 5 != 0);
    const std::uint64_t steps = i % 7, elem = std::min<std::uint64_t>(steps, i % 3);
    c[counter::steps] += steps;
    c[counter::elementary_steps] += elem;
    c[counter::empty_steps] += (elem > 0 && (i % 2) != 0);
    c[counter::tests] += i % 5;
    c[counter::successes] += (i % 5 != 0 && i % 4 == 0);
  }
  return c;
}

}  // namespace

TEST_CASE("totals are exact and identical for 1, 2 and 8 threads", "[threads]") {
  const std::uint64_t n = 200000;
  const rayprobe::counts want = expected(n);
  const rayprobe::counts one = run_on_threads(1, n);
  const rayprobe::counts two = run_on_threads(2, n);
  const rayprobe::counts eight = run_on_threads(8, n);
  CHECK(one == want);
  CHECK(two == want);
  CHECK(eight == want);
  CHECK(want.queries() == n);
  CHECK(want[counter::tests] > 0);
}

TEST_CASE("totals can be read while other threads count", "[threads]") {
  // The worker's queries must show in the totals while it runs (the live thread's block), grow
  // monotonically, and add up exactly once it has ended.
  const std::uint64_t start = rayprobe::totals().queries();
  std::atomic<bool> stop{false};
  std::uint64_t done = 0;
  std::thread worker([&] {
    std::uint64_t i = 0;
    while (!stop.load()) do_query(i++);
    done = i;
  });
  std::uint64_t last = start, reads = 0;
  bool monotonic = true;
  // Reads until the totals have grown by 1000 queries of the running worker; at most a minute.
  const auto t0 = std::chrono::steady_clock::now();
  while (last < start + 1000 && std::chrono::steady_clock::now() - t0 < std::chrono::minutes(1)) {
    const std::uint64_t q = rayprobe::totals().queries();
    monotonic = monotonic && q >= last;
    last = q;
    ++reads;
  }
  const bool seen_running = last >= start + 1000;
  stop = true;
  worker.join();
  INFO(reads << " reads, the last " << last - start << " queries past the start");
  CHECK(seen_running);
  CHECK(monotonic);
  CHECK(rayprobe::totals().queries() == start + done);
}

TEST_CASE("counts of an ended thread are kept", "[threads]") {
  rayprobe::counts_since window;
  std::thread([] { do_query(8); }).join();  // kind shadow (8 % 5 = 3 -> refracted)
  const auto c = window.elapsed();
  CHECK(c.queries() == 1);
  CHECK(c.issued(static_cast<query_kind>(8 % 5)) == 1);
  CHECK(c.hits() == 1);
}

TEST_CASE("query_counts kept in locals and committed once per query") {
  rayprobe::counts_since window;
  rayprobe::query_counts q;
  q.inner();
  q.leaf(0);
  q.leaf(4);
  q.step(rayprobe::step_kind::empty_elementary);
  q.test(true);
  q.test(false);
  rayprobe::commit(query_kind::reflected, true, q);
  rayprobe::no_counts none;
  none.inner();
  none.test(true);
  rayprobe::commit(query_kind::reflected, true, none);
  const auto c = window.elapsed();
  CHECK(c.issued(query_kind::reflected) == 1);
  CHECK(c.hits(query_kind::reflected) == 1);
  CHECK(c[counter::steps] == 4);
  CHECK(c[counter::elementary_steps] == 3);
  CHECK(c[counter::empty_steps] == 2);
  CHECK(c[counter::tests] == 2);
  CHECK(c[counter::successes] == 1);
  static_assert(rayprobe::query_counts::counting && !rayprobe::no_counts::counting);
}

TEST_CASE("test_timing_counts times the tests after a leaf, half the leaves with an extra read") {
  rayprobe::counts_since window;
  rayprobe::test_timing_counts t;
  t.test(true);  // before any leaf of the query: not timed
  CHECK(t.timed + t.paired == 0);
  t.inner();
  volatile double sink = 0;
  int single_leaves = 0, paired_leaves = 0;
  for (int leaf = 0; leaf < 64; ++leaf) {
    t.leaf(3);
    const std::uint32_t timed = t.timed, paired = t.paired, dropped = t.dropped;
    for (int k = 0; k < 3; ++k) {
      for (int i = 0; i < 200; ++i) sink = sink + 1.0;  // a "test" that takes time
      t.test(k == 0);
    }
    // A leaf's tests are all single or all paired; each is timed, or dropped when the thread
    // was preempted inside it (this machine is shared).
    CHECK(((t.paired == paired) || (t.timed == timed)));
    CHECK((t.timed - timed) + (t.paired - paired) + (t.dropped - dropped) == 3);
    if (t.paired != paired)
      ++paired_leaves;
    else if (t.timed != timed)
      ++single_leaves;
  }
  CHECK(t.timed + t.paired + t.dropped == 64 * 3);
  CHECK(t.dropped < 16);
  CHECK(single_leaves > 8);  // the coin lands both ways
  CHECK(paired_leaves > 8);
  CHECK(t.ticks > 0);
  CHECK(t.paired_ticks > 0);
  t.step(rayprobe::step_kind::generic);  // an inner step does not restart the interval
  const std::uint64_t last = t.last;
  t.step(rayprobe::step_kind::elementary);  // an elementary one does
  CHECK(t.last >= last);
  const std::uint64_t ticks = t.ticks, paired = t.paired_ticks;
  rayprobe::commit(query_kind::shadow, false, t);
  const auto c = window.elapsed();
  CHECK(c[counter::timed_tests] == t.timed);
  CHECK(c[counter::test_ticks] == ticks);
  CHECK(c[counter::paired_tests] == t.paired);
  CHECK(c[counter::paired_test_ticks] == paired);
  CHECK(c[counter::tests] == 0);  // no D figure
  CHECK(c.issued(query_kind::shadow) == 0);
  static_assert(!rayprobe::test_timing_counts::counting);
}

TEST_CASE("estimate_test_time subtracts the reads' cost measured in context") {
  // 100 single intervals of 50 ticks, 100 paired ones of 60: a read costs 10 ticks in context,
  // a test 40; the run made 400 tests, twice those timed.
  rayprobe::counts d;
  d[counter::timed_tests] = 100;
  d[counter::test_ticks] = 100 * 50;
  d[counter::paired_tests] = 100;
  d[counter::paired_test_ticks] = 100 * 60;
  const double spt = rayprobe::cycle_clock::seconds_per_tick();
  CHECK(rayprobe::estimate_test_time(d, 400).seconds == Approx(400 * 40 * spt));
  d[counter::paired_tests] = 0;  // one kind of interval missing: no estimate
  CHECK(rayprobe::estimate_test_time(d, 400).seconds < 0);
}

TEST_CASE("estimate_test_time says how much of the timed intervals the reads made") {
  const double spt = rayprobe::cycle_clock::seconds_per_tick();
  rayprobe::counts d;  // tests of 40 ticks, reads of 10: the reads make 3000 of 11000 ticks
  d[counter::timed_tests] = 100;
  d[counter::test_ticks] = 100 * 50;
  d[counter::paired_tests] = 100;
  d[counter::paired_test_ticks] = 100 * 60;
  auto e = rayprobe::estimate_test_time(d, 400);
  CHECK(e.seconds == Approx(400 * 40 * spt));
  CHECK(e.test_ticks == Approx(40));
  CHECK(e.read_ticks == Approx(10));
  CHECK(e.read_share == Approx(3000.0 / 11000.0));
  CHECK(rayprobe::t_it_timer_flag(e).empty());
  // Tests of 5 ticks under reads of 20: 6000 of 7000 ticks are the reads'.
  d[counter::test_ticks] = 100 * 25;
  d[counter::paired_test_ticks] = 100 * 45;
  e = rayprobe::estimate_test_time(d, 400);
  CHECK(e.seconds == Approx(400 * 5 * spt));
  CHECK(e.read_share == Approx(6000.0 / 7000.0));
  const std::string flag = rayprobe::t_it_timer_flag(e);
  CHECK(flag.find("reads made 86% of the timed intervals (a test 5.0 ticks, a read 20.0") !=
        std::string::npos);
  // Past the limit (75%): flagged; at it (50%): not.
  d[counter::test_ticks] = 100 * 30;  // tests of 10 ticks, reads of 20: 6000 of 8000
  d[counter::paired_test_ticks] = 100 * 50;
  CHECK_FALSE(rayprobe::t_it_timer_flag(rayprobe::estimate_test_time(d, 400)).empty());
  d[counter::test_ticks] = 100 * 50;  // tests of 30, reads of 20: 6000 of 12000
  d[counter::paired_test_ticks] = 100 * 70;
  e = rayprobe::estimate_test_time(d, 400);
  CHECK(e.read_share == Approx(rayprobe::max_read_share));
  CHECK(rayprobe::t_it_timer_flag(e).empty());
  // Reads dearer than the intervals (a negative difference): T_IT 0, the share at most 1.
  d[counter::test_ticks] = 100 * 20;
  d[counter::paired_test_ticks] = 100 * 45;
  e = rayprobe::estimate_test_time(d, 400);
  CHECK(e.seconds == 0);
  CHECK(e.read_share == 1);
}

TEST_CASE("per_call_timing flags YRAT from the repeat whose reads made the largest share") {
  const auto estimate = [](double seconds, double share, double test, double read) {
    rayprobe::test_time_estimate e;
    e.seconds = seconds;
    e.read_share = share;
    e.test_ticks = test;
    e.read_ticks = read;
    return e;
  };
  const auto quiet = estimate(2.0, 0.3, 40, 10), loud = estimate(1.0, 0.8, 4, 16);
  const rayprobe::test_time_estimate none;  // nothing timed
  rayprobe::per_call_timing p;
  rayprobe::observations o;
  p.flag(o);  // nothing measured: no flag
  CHECK(o.T_IT_flags.empty());
  CHECK_FALSE(p.fell_back());
  CHECK(p.take(none) < 0);  // nothing timed: no estimate, the cost model takes over
  CHECK(p.fell_back());
  p.flag(o);
  CHECK(o.T_IT_flags.empty());
  CHECK(p.take(quiet) == 2.0);
  p.flag(o);
  CHECK(o.T_IT_flags.empty());  // 30%: no flag
  CHECK(p.take(loud) == 1.0);
  CHECK(p.take(quiet) == 2.0);  // a later, quieter repeat does not hide the loud one
  p.flag(o);
  REQUIRE(o.T_IT_flags.size() == 1);
  CHECK(o.T_IT_flags[0].find("reads made 80%") != std::string::npos);
  CHECK(o.T_IT_flags[0].find("a test 4.0 ticks, a read 16.0") != std::string::npos);
}

TEST_CASE("counts arithmetic and names") {
  rayprobe::counts a, b;
  a[counter::tests] = 5;
  b[counter::tests] = 2;
  a[rayprobe::issued_counter(query_kind::shadow)] = 3;
  CHECK((a - b)[counter::tests] == 3);
  CHECK((a + b)[counter::tests] == 7);
  CHECK(a.queries() == 3);
  CHECK(a != b);
  CHECK(std::string(rayprobe::name(counter::empty_steps)) == "empty_steps");
  CHECK(std::string(rayprobe::name(query_kind::refracted)) == "refracted");
  CHECK(rayprobe::hit_counter(query_kind::other) == counter::other_hit);
}

TEST_CASE("reset_totals clears the totals when no other thread counts") {
  do_query(0);
  rayprobe::reset_totals();
  CHECK(rayprobe::totals() == rayprobe::counts{});
  do_query(4);
  CHECK(rayprobe::totals().queries() == 1);
}
