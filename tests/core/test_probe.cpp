#include <catch2/catch.hpp>
#include <rayprobe/method/measure.hpp>
#include <rayprobe/probe/hooks.hpp>
#include <rayprobe/probe/probe.hpp>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace {

// A one-dimensional toy renderer: objects are intervals on a line, a query is a point and the
// first interval (in list order) holding it is the hit. The "RSA" scans a list of leaves of four
// intervals each: one step per leaf, one test per interval.
struct span {
  double lo, hi;
};
struct toy_hit {
  const span* object = nullptr;
  double t = 0;
};
struct toy_query {
  double x;
};

struct toy_world {
  std::vector<span> spans;
  std::atomic<int> rsa_calls{0};

  explicit toy_world(int n) {
    for (int i = 0; i < n; ++i) spans.push_back({i * 1.0, i * 1.0 + 0.5});
  }
  static bool test(const span& s, const toy_query& q, toy_hit& h) {
    if (q.x < s.lo || q.x > s.hi) return false;
    h.object = &s;
    h.t = q.x - s.lo;
    return true;
  }
  bool closest(const toy_query& q, toy_hit& h) {
    rsa_calls.fetch_add(1, std::memory_order_relaxed);
    for (std::size_t leaf = 0; leaf < spans.size(); leaf += 4) {
      RAYPROBE_STEP_LEAF(4);
      for (std::size_t i = leaf; i < leaf + 4 && i < spans.size(); ++i) {
        const bool ok = test(spans[i], q, h);
        RAYPROBE_TEST(ok);
        if (ok) return true;
      }
    }
    return false;
  }
};

auto make_toy_probe(std::uint32_t units = 1) {
  return rayprobe::make_probe<toy_query, toy_hit>(
      [](const toy_hit& h) { return h.object; },
      [](const span* s, const toy_query& q, toy_hit& h) { return toy_world::test(*s, q, h); },
      [](const toy_query& q) { return rayprobe::fingerprint_of(q.x); }, units);
}
using toy_probe = decltype(make_toy_probe());

// One render: `n` queries at x = 0.1, 0.35, 0.6, ... (about half inside an interval), in `units`
// rows, on `threads` threads (each takes every threads-th row). Returns a hash of the answers.
std::uint64_t render(toy_probe& p, toy_world& w, int n, std::uint32_t units = 1,
                     unsigned threads = 1, double shift = 0) {
  std::vector<std::uint64_t> row_hash(units, 0);
  auto work = [&](unsigned t) {
    for (std::uint32_t u = t; u < units; u += threads) {
      p.unit(u);
      std::uint64_t h = 1469598103934665603ull;
      for (int i = static_cast<int>(u); i < n; i += static_cast<int>(units)) {
        toy_hit hit;
        const bool found =
            p.shoot(rayprobe::query_kind::primary, toy_query{0.1 + 0.25 * i + shift}, hit,
                    [&](const toy_query& q, toy_hit& out) { return w.closest(q, out); });
        h = (h ^ (found ? static_cast<std::uint64_t>(hit.object - w.spans.data()) + 1 : 0)) *
            1099511628211ull;
      }
      row_hash[u] = h;
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (auto& t : pool) t.join();
  p.unit(0);
  std::uint64_t h = 0;
  for (std::uint64_t x : row_hash) h = h * 31 + x;
  return h;
}

}  // namespace

TEST_CASE(
    "the probe counts and records in a counted run, counts nothing in a timed run, and replays one "
    "test a hit") {
  toy_world w(40);
  auto p = make_toy_probe();
  const rayprobe::counts_since counted_window;
  p.begin_count({"toy", 0, "points", 0});
  const std::uint64_t h0 = render(p, w, 200);
  const rayprobe::probe_run c = p.end();
  const rayprobe::counts counted = counted_window.elapsed();
  CHECK(c.invariants.issued(rayprobe::query_kind::primary) == 200);
  const std::uint64_t hits = c.invariants.hits(rayprobe::query_kind::primary);
  CHECK(hits == 80);  // x = 0.1 + 0.25 i lies in [k, k + 0.5] for i = 0, 1 (mod 4), up to x <= 39.5
  CHECK(counted.queries() == 200);
  CHECK(counted.hits() == hits);
  CHECK(counted[rayprobe::counter::tests] > 200);
  CHECK(counted[rayprobe::counter::successes] == hits);
  REQUIRE(p.recorded() != nullptr);
  CHECK(p.recorded()->queries() == 200);
  CHECK(p.objects() == 40);

  const int calls = w.rsa_calls.load();
  const rayprobe::counts_since timed_window;
  p.begin_time();
  CHECK(render(p, w, 200) == h0);
  const rayprobe::probe_run t = p.end();
  CHECK(timed_window.elapsed() == rayprobe::counts{});  // every hook off
  CHECK(t.invariants == c.invariants);
  CHECK(w.rsa_calls.load() == 2 * calls);

  for (auto kind : {rayprobe::replay_kind::checked, rayprobe::replay_kind::plain,
                    rayprobe::replay_kind::per_call}) {
    const rayprobe::counts_since replay_window;
    p.begin_replay(kind);
    CHECK(render(p, w, 200) == h0);  // the same answers
    const rayprobe::probe_run r = p.end();
    CHECK(replay_window.elapsed() == rayprobe::counts{});
    CHECK(r.invariants == c.invariants);
    CHECK(r.replayed == hits);               // one test a hit, none for a miss
    CHECK(w.rsa_calls.load() == 2 * calls);  // the RSA is never called
  }
  CHECK(p.kept_tests() == hits);  // the checked replay's tests, kept for the batch estimator
  CHECK(p.per_call_ticks() > 0);
  CHECK(p.retime(1) > 0);
  CHECK(p.failing_test_seconds() > 0);
  const rayprobe::counts_since tit_window;  // the hooks time the tests, count nothing
  p.begin_time_tests();
  CHECK(render(p, w, 200) == h0);
  CHECK(p.end().invariants == c.invariants);
  const rayprobe::counts tit = tit_window.elapsed();
  CHECK(tit[rayprobe::counter::steps] == 0);
  CHECK(tit[rayprobe::counter::tests] == 0);
  CHECK(tit.queries() == 0);
  CHECK(tit[rayprobe::counter::timed_tests] + tit[rayprobe::counter::paired_tests] > 0);
  // Both kinds of interval were timed, so T_IT has an estimate (-1 otherwise); its size is a
  // measurement of this machine's moment (0 when the read cost swamps these tiny tests), not a
  // fact to test.
  CHECK(rayprobe::estimate_test_time(tit, static_cast<double>(counted[rayprobe::counter::tests]))
            .seconds >=
        0);
  CHECK(rayprobe::hooks_active());  // end() leaves the hooks on
}

TEST_CASE("a replay of other queries stops with the first differing query's unit and index") {
  toy_world w(40);
  auto p = make_toy_probe();
  p.begin_count({"toy", 0, "points", 0});
  (void)render(p, w, 100);
  (void)p.end();
  p.begin_replay(rayprobe::replay_kind::checked);
  (void)render(p, w, 100, 1, 1, 0.01);  // every query moved
  CHECK_THROWS_WITH(p.end(), Catch::Contains("unit 0, query 0: recorded fingerprint") &&
                                 Catch::Contains("differs from the recorded one"));
  p.begin_replay(rayprobe::replay_kind::checked);
  (void)render(p, w, 90);  // fewer queries
  CHECK_THROWS_WITH(p.end(), Catch::Contains("unit 0: 100 queries recorded, 90 replayed"));
  CHECK(p.phase() == rayprobe::probe_phase::off);
}

TEST_CASE("a query in a work unit the probe does not have is an error of the run, not a crash") {
  toy_world w(8);
  auto p = make_toy_probe(2);
  p.begin_count({"toy", 0, "points", 0});
  (void)render(p, w, 30, 3);  // three rows on a probe of two units
  CHECK_THROWS_WITH(p.end(), Catch::Contains("work unit 2 out of range: the probe has 2 units"));
}

TEST_CASE("an integral object handle is the recorded id itself") {
  std::vector<span> spans{{0, 1}, {2, 3}, {4, 5}};
  struct id_hit {
    int id = -1;
  };
  auto p = rayprobe::make_probe<double, id_hit>(
      [](const id_hit& h) { return h.id; },
      [&](int id, const double& x, id_hit& h) {
        const bool ok = x >= spans[static_cast<std::size_t>(id)].lo &&
                        x <= spans[static_cast<std::size_t>(id)].hi;
        if (ok) h.id = id;
        return ok;
      },
      [](const double& x) { return rayprobe::fingerprint_of(x); });
  auto scan = [&](const double& x, id_hit& h) {
    for (int i = 2; i >= 0; --i) {  // the last one first: ids must not follow first-met order
      RAYPROBE_TEST(x >= spans[static_cast<std::size_t>(i)].lo &&
                    x <= spans[static_cast<std::size_t>(i)].hi);
      if (x >= spans[static_cast<std::size_t>(i)].lo &&
          x <= spans[static_cast<std::size_t>(i)].hi) {
        h.id = i;
        return true;
      }
    }
    return false;
  };
  p.begin_count({"ids", 0, "points", 0});
  for (double x : {4.5, 0.5, 9.0}) {
    id_hit h;
    (void)p.shoot(rayprobe::query_kind::primary, x, h, scan);
  }
  (void)p.end();
  const auto& rec = p.recorded()->unit(0);
  REQUIRE(rec.size() == 3);
  CHECK(rec[0].id == 2);
  CHECK(rec[1].id == 0);
  CHECK(rec[2].id == rayprobe::no_id);
  CHECK(p.objects() == 3);
}

TEST_CASE("counts and recordings are the same on one and on two threads", "[threads]") {
  toy_world w(60);
  auto run = [&](unsigned threads) {
    auto p = make_toy_probe(12);
    const rayprobe::counts_since window;
    p.begin_count({"toy", 0, "points", 0});
    const std::uint64_t h = render(p, w, 600, 12, threads);
    const rayprobe::probe_run r = p.end();
    return std::make_tuple(window.elapsed(), p.recorded()->digest(), h, r.threads);
  };
  const auto [c1, d1, h1, t1] = run(1);
  const auto [c2, d2, h2, t2] = run(2);
  CHECK(c1 == c2);
  CHECK(d1 == d2);
  CHECK(h1 == h2);
  CHECK(t1 == 1);
  CHECK(t2 == 2);
}

TEST_CASE("measure runs the protocol over a renderer and gives its row, the same counts every time",
          "[threads]") {
  toy_world w(40);
  auto p = make_toy_probe(4);
  int builds = 0, renders = 0;
  rayprobe::renderer r;
  r.scene = "toy:40";
  r.rsa = "list of leaves";
  r.objects = 40;
  r.build = [&] { ++builds; };
  r.render = [&] {
    ++renders;
    return render(p, w, 2000, 4, 2);
  };
  r.census = [] { return rayprobe::census{0, 10, 0, 40}; };
  rayprobe::measure_settings s;
  s.repeats = 3;
  std::vector<std::string> phases;
  s.progress = [&](const char* phase, int, int) { phases.push_back(phase); };
  const rayprobe::minimum_test_output a = rayprobe::measure(p, r, s);
  CHECK(builds == 1);
  CHECK(renders == 2 + 2 + 3 * 3);  // counted, checked replay; warm-up timed + replay; 3 repeats of
                                    // timed, replay, T_IT
  CHECK(phases == std::vector<std::string>{"build", "counted", "warm-up", "timed", "replay",
                                           "timed", "replay", "timed", "replay"});
  CHECK(a.NRAYS.value() == 2000);
  CHECK(a.rSI.value() == Approx(0.04));  // 80 of 2000 points lie in an interval
  CHECK(a.NE.value() == 10);
  CHECK(a.YRUN.value() > 1);  // the scan makes many tests a query; the ideal RSA one
  CHECK(a.TR.value() > 0);
  REQUIRE(a.YRAT.has_value());  // T_IT by the hooks' per-call timers
  CHECK(a.YRAT.value() >=
        0);  // the toy's tests cost less than a counter read: at the timers' limit
  CHECK(a.YRAT.estimator() == "per-call");
  const rayprobe::minimum_test_output b = rayprobe::measure(p, r, s);
  CHECK(a.NRAYS.value() == b.NRAYS.value());
  CHECK(a.rITM.value() == b.rITM.value());
  CHECK(a.NTS.value() == b.NTS.value());
  CHECK(a.NETS.value() == b.NETS.value());
}

TEST_CASE("measure refuses a render that is not deterministic, naming the run") {
  toy_world w(40);
  auto p = make_toy_probe();
  int n = 0;
  rayprobe::renderer r;
  r.render = [&] {
    ++n;
    return render(p, w, 100, 1, 1, n >= 2 ? 0.01 : 0.0);  // the checked replay's queries moved
  };
  rayprobe::measure_settings s;
  s.repeats = 2;
  CHECK_THROWS_WITH(rayprobe::measure(p, r, s),
                    Catch::Contains("unit 0, query 0: recorded fingerprint"));
  CHECK(p.phase() == rayprobe::probe_phase::off);
  CHECK(rayprobe::hooks_active());

  int m = 0;
  r.render = [&] {
    (void)render(p, w, 100);
    return std::uint64_t(++m == 3 ? 7 : 0);  // the warm-up timed run's output differs
  };
  CHECK_THROWS_WITH(
      rayprobe::measure(p, r, s),
      Catch::Contains("timed run 1's output hash 0000000000000007 differs from the counted run's"));
}

TEST_CASE("measure refuses a counted run without counts, and a timed run that counts") {
  toy_world w(40);
  auto p = make_toy_probe();
  rayprobe::renderer r;
  r.render = [&] {  // an RSA with no hooks: what a hooks-off copy of the traversal looks like
    for (int i = 0; i < 10; ++i) {
      toy_hit h;
      (void)p.shoot(rayprobe::query_kind::primary, toy_query{0.1 * i}, h,
                    [&](const toy_query& q, toy_hit& out) {
                      for (const span& sp : w.spans)
                        if (toy_world::test(sp, q, out)) return true;
                      return false;
                    });
    }
    return std::uint64_t{0};
  };
  CHECK_THROWS_WITH(rayprobe::measure(p, r),
                    Catch::Contains("counted no traversal step and no intersection test") &&
                        Catch::Contains("one definition rule"));

  r.render = [&] {  // counts committed by hand in a timed run
    const std::uint64_t h = render(p, w, 50);
    if (p.phase() == rayprobe::probe_phase::time) {
      rayprobe::query_counts q;
      q.test(true);
      rayprobe::commit(rayprobe::query_kind::other, true, q);
    }
    return h;
  };
  CHECK_THROWS_WITH(rayprobe::measure(p, r),
                    Catch::Contains("warm-up timed run 1 counted 1 tests, 1 queries"));
}
