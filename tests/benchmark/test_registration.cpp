#include <catch2/catch.hpp>

#include "bench_helpers.hpp"

#include <rayprobe/benchmark/benchmark.hpp>
#include <rayprobe/scene/spd/spd.hpp>
#include <rayprobe/tp/experiment.hpp>

#include <atomic>
#include <map>
#include <set>
#include <string>

using namespace rayprobe;

namespace {

// The counter names a row must carry: every figure with a value, and rays/s.
std::set<std::string> expected_counters(const minimum_test_output& r) {
  std::set<std::string> s;
  for (const auto& c : columns())
    if ((r.*(c.member)).has_value()) s.insert(c.key);
  if (r.NRAYS.has_value() && r.TR.has_value() && r.TR.value() > 0) s.insert("rays/s");
  return s;
}

void check_counters(const benchmark::BenchmarkReporter::Run& run, const minimum_test_output& r,
                    const std::string& spec) {
  std::set<std::string> names;
  for (const auto& [k, v] : run.counters) names.insert(k);
  CHECK(names == expected_counters(r));
  for (const auto& c : columns()) {
    const figure& f = r.*(c.member);
    if (!f.has_value()) continue;
    CAPTURE(c.key);
    const auto& counter = run.counters.at(c.key);
    CHECK(counter.value == f.value());  // exact: one iteration, nothing averaged away
    const bool count = c.format == figure_format::count;
    CHECK(counter.flags ==
          (count ? benchmark::Counter::kDefaults : benchmark::Counter::kAvgIterations));
  }
  CHECK(run.iterations == 1);
  CHECK(run.report_label == gbench::label(r, spec));
  CHECK(run.report_label.rfind(
            "rayprobe 1 | scene " + r.scene + " | rsa " + r.rsa + " | spec " + spec + " | ", 0) ==
        0);
}

}  // namespace

TEST_CASE("a matrix registers one benchmark per scene x RSA x setting cell") {
  gbench::matrix m;
  m.scenes = {"alpha:1", "beta:2"};
  m.rsas = {{"grid", {"D=1", "D=2"}}, {"bvh", {""}}};
  const auto cells = m.cells();
  REQUIRE(cells.size() == 6);
  CHECK(cells[0].spec() == "grid:D=1");
  CHECK(cells[2].spec() == "bvh");

  std::map<std::string, minimum_test_output> made;  // by benchmark name
  gbench::registration reg;
  reg.family = "reg_test";
  const auto benches = gbench::register_matrix(
      m,
      [&](const gbench::cell& c) {
        minimum_test_output r = bench_test::synthetic_row(
            c.scene, c.spec(), 0.01 + 0.001 * static_cast<double>(made.size()));
        made[gbench::benchmark_name(reg, c)] = r;
        return r;
      },
      reg);
  CHECK(benches.size() == 6);

  const auto runs = bench_test::run("^reg_test/");
  REQUIRE(runs.size() == 6);
  std::set<std::string> names;
  for (const auto& run : runs) {
    const std::string base = run.run_name.function_name;
    names.insert(base);
    REQUIRE(made.count(base));
    check_counters(run, made.at(base), made.at(base).rsa);  // the synthetic rows' RSA is the spec
    // The time column is TR (manual time, one iteration).
    CHECK(run.GetAdjustedRealTime() == Approx(made.at(base).TR.value() * 1e3));  // milliseconds
  }
  CHECK(names == std::set<std::string>{"reg_test/alpha:1/grid:D=1", "reg_test/alpha:1/grid:D=2",
                                       "reg_test/alpha:1/bvh", "reg_test/beta:2/grid:D=1",
                                       "reg_test/beta:2/grid:D=2", "reg_test/beta:2/bvh"});
}

TEST_CASE("a cell whose row function throws is a failed benchmark with the message") {
  gbench::matrix m{{"gamma:1"}, {{"naive", {""}}}};
  gbench::registration reg;
  reg.family = "throw_test";
  gbench::register_matrix(
      m,
      [](const gbench::cell&) -> minimum_test_output {
        throw usage_error("rayprobe.test", "no such scene");
      },
      reg);
  const auto runs = bench_test::run("^throw_test/");
  REQUIRE(runs.size() == 1);
  CHECK(runs[0].error_occurred);
  CHECK(runs[0].error_message.find("no such scene") != std::string::npos);
  CHECK(runs[0].counters.empty());
  CHECK_THROWS_AS(gbench::register_matrix(m, gbench::row_function{}), usage_error);
}

TEST_CASE("experiments run through the protocol, and counters are the protocol's row") {
  // A synthetic experiment: 10 queries, 6 hits, 30 tests (7 successful), 50 steps; fixed times.
  auto make = [](const gbench::cell& c) {
    experiment e;
    e.scene = c.scene;
    e.rsa = c.spec();
    e.objects = 42;
    e.census = census{3, 4, 1, 50};
    e.TB = {0.002};
    e.counted_run = [] {
      counts tp;
      for (int i = 0; i < 10; ++i) {
        query_counts q;
        for (int s = 0; s < 5; ++s) q.inner();
        for (int t = 0; t < 3; ++t) q.test(i < 6 && t == 0 ? true : (i == 0 && t == 1));
        commit(query_kind::primary, i < 6, q);
        ++tp[counter::primary_issued];
        if (i < 6) ++tp[counter::primary_hit];
      }
      return tp;
    };
    e.timed_run = [] { return timed_times{0.010, 0.004}; };
    e.replay_run = [] {
      replay_times r;
      r.TR_MIN = 0.003;
      r.TMIN_RSA = 0.001;
      r.invariants[counter::primary_issued] = 10;
      r.invariants[counter::primary_hit] = 6;
      return r;
    };
    e.TMIN_estimator = "synthetic";
    e.T_IT_estimator = "synthetic";
    return e;
  };
  protocol_settings p;
  p.repeats = 2;
  gbench::registration reg;
  reg.family = "exp_test";
  gbench::register_experiments({{"delta:1"}, {{"mine", {"a=1"}}}}, make, p, reg);
  const auto runs = bench_test::run("^exp_test/");
  REQUIRE(runs.size() == 1);
  const minimum_test_output want = run_experiment(make({"delta:1", "mine", "a=1"}), p);
  check_counters(runs[0], want, "mine:a=1");
  CHECK(runs[0].counters.at("YRUN").value ==
        Approx((0.010 - 0.002) / 0.001));  // paired with the replay
  CHECK(runs[0].counters.at("YAPP").value == Approx(2.0));
  CHECK(runs[0].counters.at("YRAT").value == Approx(0.004 / 0.008));
  CHECK(runs[0].counters.at("rITM").value == Approx(30.0 / 6.0));
  CHECK(runs[0].counters.at("NTS").value == Approx(5.0));
  CHECK(runs[0].counters.at("NG").value == 3);
}

TEST_CASE("an SPD cell's counters equal the row of its experiment") {
  const auto s = scene::spd::generate("tetra", 1);
  const auto p = std::make_shared<const scene::prepared_scene>(s);
  tp::experiment_settings st;
  st.tp.resolution = 16;
  st.repeats = 2;
  minimum_test_output row;
  int calls = 0;
  gbench::registration reg;
  reg.family = "spd_test";
  gbench::register_matrix(
      {{"tetra:1"}, {{"bvh", {"leaf=2"}}, {"grid", {"rule=woo,D=1"}}}},
      [&](const gbench::cell& c) {
        ++calls;
        row = tp::run_spd_experiment(s, p, c.spec(), st).row;
        return row;
      },
      reg);
  const auto runs = bench_test::run("^spd_test/tetra:1/bvh");
  REQUIRE(runs.size() == 1);
  CHECK(calls == 1);
  CHECK(runs[0].run_name.function_name == "spd_test/tetra:1/bvh:leaf=2");
  check_counters(runs[0], row, "bvh:leaf=2");
  CHECK(row.rsa != "bvh:leaf=2");  // the built RSA names every setting; the spec is as registered
  for (const char* k : {"N", "NG", "NE", "NEE", "NER", "rITM", "NTS", "NETS", "NEETS", "TB", "TR",
                        "NRAYS", "rSI", "TMIN_RSA", "TAPP"})
    CHECK(runs[0].counters.count(k) == 1);
  CHECK(runs[0].counters.at("NRAYS").value == static_cast<double>(row.invariants->queries()));
}

TEST_CASE("the console label names the flagged and missing figures only") {
  const auto r = bench_test::synthetic_row("s", "r", 0.01);
  const std::string full = gbench::label(r);
  CHECK(full.rfind("rayprobe 1 | scene s | rsa r | ", 0) == 0);
  CHECK(full.find("does not expose %7C its references") != std::string::npos);  // '|' escaped
  CHECK(gbench::short_label(full) == "! TR; undef rITM YRAT; n/o NER");
  CHECK(gbench::short_label("something else") == "something else");
}
