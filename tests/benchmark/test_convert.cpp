#include <catch2/catch.hpp>

#include "bench_helpers.hpp"

#include <rayprobe/benchmark/benchmark.hpp>
#include <rayprobe/method/report.hpp>

#if RAYPROBE_HAVE_NLOHMANN_JSON
#include <nlohmann/json.hpp>
#endif

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace rayprobe;

namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void check_same_figure(const figure& a, const figure& b) {
  CHECK(a.state() == b.state());
  if (a.has_value()) CHECK(a.value() == b.value());  // exact: 17 significant digits both ways
  CHECK(a.reason() == b.reason());
  CHECK(a.estimator() == b.estimator());
  CHECK(a.flag() == b.flag());
  CHECK(a.has_spread() == b.has_spread());
  if (a.has_spread() && b.has_spread()) {
    CHECK(a.spread_of().min == b.spread_of().min);
    CHECK(a.spread_of().max == b.spread_of().max);
    CHECK(a.spread_of().cv == b.spread_of().cv);
    CHECK(a.spread_of().repeats == b.spread_of().repeats);
  }
}

void check_same_row(const minimum_test_output& a, const minimum_test_output& b) {
  CHECK(a.scene == b.scene);
  CHECK(a.rsa == b.rsa);
  for (const auto& c : columns()) {
    CAPTURE(c.key);
    check_same_figure(a.*(c.member), b.*(c.member));
  }
  REQUIRE(a.invariants.has_value() == b.invariants.has_value());
  if (a.invariants) CHECK(*a.invariants == *b.invariants);
  CHECK(a.events == b.events);
  CHECK(a.notes == b.notes);
}

std::string error_of(const std::string& text) {
  try {
    gbench::from_benchmark_json(text, "x.json");
  } catch (const parse_error& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("a benchmark JSON converts back to the same rows, figure by figure") {
  std::vector<minimum_test_output> made;
  gbench::registration reg;
  reg.family = "json_test";
  gbench::register_matrix(
      {{"s1:1", "s2:2"}, {{"grid", {"D=1"}}, {"bvh", {""}}}},
      [&](const gbench::cell& c) {
        made.push_back(bench_test::synthetic_row(c.scene, c.spec(), 0.02 + 0.01 * made.size()));
        if (made.size() == 2) made.back().NG = figure::undefined("a reason with 100% and\nnewline");
        return made.back();
      },
      reg);
  const std::string text = bench_test::run_json("^json_test/");
  const gbench::conversion c = gbench::from_benchmark_json(text, "in-memory.json");
  REQUIRE(c.table.rows.size() == made.size());
  REQUIRE(made.size() == 4);
  for (std::size_t i = 0; i < made.size(); ++i) check_same_row(c.table.rows[i], made[i]);
  CHECK(c.specs == std::vector<std::string>{"grid:D=1", "bvh", "grid:D=1", "bvh"});
  CHECK(c.failed.empty());
  // The paper table renders from the converted rows exactly as from the originals.
  result_table original = c.table;
  original.rows = made;
  CHECK(render(c.table, output_format::text) == render(original, output_format::text));
  CHECK(render(c.table, output_format::markdown).find("| s2:2 |") != std::string::npos);
}

TEST_CASE("repetitions merge: counts must agree, times become medians with their spread") {
  int call = 0;
  gbench::registration reg;
  reg.family = "rep_test";
  for (auto* b : gbench::register_matrix(
           {{"r:1"}, {{"bvh", {""}}}},
           [&](const gbench::cell&) {
             ++call;
             return bench_test::synthetic_row("r:1", "bvh", 0.01 * call);
           },
           reg))
    b->Repetitions(3);
  const gbench::conversion c =
      gbench::from_benchmark_json(bench_test::run_json("^rep_test/"), "reps.json");
  REQUIRE(c.table.rows.size() == 1);  // aggregates (mean, median, stddev, cv) are left out
  const minimum_test_output& r = c.table.rows[0];
  CHECK(r.TR.value() == Approx(0.02));  // median of the three repetitions' TR
  REQUIRE(r.TR.has_spread());
  CHECK(r.TR.spread_of().repeats == 3);
  CHECK(r.TR.spread_of().min == Approx(0.01));
  CHECK(r.TR.spread_of().max == Approx(0.03));
  CHECK(r.TR.flagged());
  CHECK(r.NTS.value() == Approx(7.123456789));
  CHECK(r.rITM.state() == figure_state::undefined);
  CHECK(r.notes.back().find("medians of 3 Google Benchmark repetitions") != std::string::npos);

  int n = 0;
  reg.family = "nondet_test";
  for (auto* b : gbench::register_matrix(
           {{"r:1"}, {{"bvh", {""}}}},
           [&](const gbench::cell&) {
             auto row = bench_test::synthetic_row("r:1", "bvh", 0.01);
             row.NRAYS = figure::of(5000 + n++);
             return row;
           },
           reg))
    b->Repetitions(2);
  const std::string e = error_of(bench_test::run_json("^nondet_test/"));
  CHECK(
      e.find("NRAYS differs between repetitions (5000 and 5001): the runs are not deterministic") !=
      std::string::npos);
}

TEST_CASE("the committed rayprobe_gbench JSON converts to the figures its counters hold") {
  const std::string path = std::string(RAYPROBE_TEST_DATA) + "/benchmark/spd_small.json";
  const gbench::conversion c = gbench::read_benchmark_json(path);
  REQUIRE(c.table.rows.size() == 4);
  CHECK(c.table.rows[0].scene == "tetra:2");
  CHECK(c.table.rows[0].rsa.rfind("bvh", 0) == 0);
  CHECK(c.failed.empty());
  bool has_machine = false;
  for (const auto& [k, v] : c.table.settings) has_machine |= k == "machine" && !v.empty();
  CHECK(has_machine);  // the program's custom context becomes the table's settings
  for (const auto& r : c.table.rows) {
    REQUIRE(r.invariants);
    CHECK(r.NRAYS.value() == static_cast<double>(r.invariants->queries()));
    CHECK(r.rSI.value() ==
          Approx(static_cast<double>(r.invariants->hits()) / r.invariants->queries()));
  }
  const std::string text = render(c.table, output_format::text);
  CHECK(text.find("YRUN") != std::string::npos);
  CHECK(text.find("balls:1") != std::string::npos);

#if RAYPROBE_HAVE_NLOHMANN_JSON
  // Read the same file with another JSON library: every counter is the converted figure's value,
  // and a figure without a counter has no value.
  const auto j = nlohmann::json::parse(read_file(path));
  std::size_t i = 0;
  for (const auto& b : j.at("benchmarks")) {
    if (b.value("run_type", "") != "iteration") continue;
    REQUIRE(i < c.table.rows.size());
    const minimum_test_output& r = c.table.rows[i++];
    CHECK(b.at("label").get<std::string>().find("scene " + r.scene + " | rsa " + r.rsa) !=
          std::string::npos);
    for (const auto& col : columns()) {
      CAPTURE(r.scene, r.rsa, col.key);
      const figure& f = r.*(col.member);
      if (b.contains(col.key)) {
        REQUIRE(f.has_value());
        CHECK(f.value() == b.at(col.key).get<double>());
      } else {
        CHECK(!f.has_value());
      }
    }
    // Google Benchmark's time column is TR in milliseconds.
    CHECK(b.at("real_time").get<double>() == Approx(r.TR.value() * 1e3));
  }
  CHECK(i == c.table.rows.size());
  // The report's JSON of the converted rows parses too.
  const auto out = nlohmann::json::parse(render(c.table, output_format::json));
  CHECK(out.at("rows").size() == 4);
#endif
}

TEST_CASE("malformed benchmark JSON gives a clear error with the place") {
  // Malformed JSON: the file, the line and column of the byte the reader stopped at, nlohmann's
  // reason.
  CHECK(error_of("{\"benchmarks\": [") ==
        "[rayprobe.benchmark] x.json:1:17: malformed JSON: syntax error while parsing value - "
        "unexpected end of input; "
        "expected '[', '{', or a literal");
  CHECK(error_of("{\n  \"benchmarks\": [1 2]\n}") ==
        "[rayprobe.benchmark] x.json:2:20: malformed JSON: syntax error while parsing array - "
        "unexpected number "
        "literal; expected ']'");
  CHECK(error_of("[1]").find("expected a Google Benchmark JSON object, found an array") !=
        std::string::npos);
  CHECK(error_of("{\"context\": {}}").find("expected a member \"benchmarks\"") !=
        std::string::npos);
  CHECK(error_of("{\"benchmarks\": {}}").find("\"benchmarks\" must be an array, found an object") !=
        std::string::npos);
  CHECK(error_of("{\"benchmarks\": [{\"name\": \"other\", \"real_time\": 1}]}")
            .find("no benchmark of a rayprobe matrix") != std::string::npos);
  CHECK(
      error_of("{\"benchmarks\": [3]}") ==
      "[rayprobe.benchmark] x.json: benchmarks[0]: a benchmark must be an object, found a number");
  CHECK(error_of("{\"benchmarks\": [] } x").find("x.json:1:21: malformed JSON: ") !=
        std::string::npos);
  CHECK(error_of("{\"benchmarks\": [] } x").find("expected end of input") != std::string::npos);
  CHECK(error_of("{\"a\": \"\\q\"}").find("x.json:1:9: malformed JSON: ") != std::string::npos);
  CHECK(error_of("{\"a\": \"\\q\"}").find("forbidden character after backslash") !=
        std::string::npos);
  CHECK(error_of("{\"a\": 01}").find("x.json:1:8: malformed JSON: ") != std::string::npos);
  CHECK(error_of(std::string(500, '[')) ==
        "[rayprobe.benchmark] x.json:1:201: arrays and objects nesting deeper than 200 levels");
  CHECK(error_of("{\"benchmarks\": [1e999]}") ==
        "[rayprobe.benchmark] x.json: malformed JSON: number overflow parsing '1e999'");
  // A place after Google Benchmark's non-finite words is a place in the file as written.
  CHECK(error_of("[NaN, -Infinity, 1 2]").find("x.json:1:20: malformed JSON: ") !=
        std::string::npos);

  // A matrix benchmark whose counters do not hold its figures.
  gbench::registration reg;
  reg.family = "bad_test";
  gbench::register_matrix(
      {{"b:1"}, {{"bvh", {""}}}},
      [](const gbench::cell&) { return bench_test::synthetic_row("b:1", "bvh", 0.01); }, reg);
  const std::string good = bench_test::run_json("^bad_test/");
  REQUIRE(gbench::from_benchmark_json(good).table.rows.size() == 1);
  auto edit = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const auto p = s.find(from);
    REQUIRE(p != std::string::npos);
    return s.replace(p, from.size(), to);
  };
  CHECK(error_of(edit("\"NTS\":", "\"NTSx\":"))
            .find("benchmark 'bad_test/b:1/bvh/iterations:1/manual_time': figure NTS has "
                  "neither a counter nor a reason in the label") != std::string::npos);
  CHECK(error_of(edit("\"NTS\": ", "\"NTS\": \"7\", \"x\": "))
            .find("counter NTS must be a finite number") != std::string::npos);
  CHECK(error_of(edit("\"NTS\": ", "\"NTS\": NaN, \"x\": "))
            .find("counter NTS must be a finite number") != std::string::npos);
  CHECK(error_of(edit("| scene b:1", "| colour b:1")).find("unknown label item 'colour b:1'") !=
        std::string::npos);
  CHECK(error_of(edit("| est TB wall", "| est TBX wall")).find("names no figure") !=
        std::string::npos);
  CHECK(error_of(edit("rsa bvh", "rsa bvh%zz")).find("bad '%' escape") != std::string::npos);
  CHECK(error_of(edit("tests=9000", "tests=9x")).find("expected a count after 'tests='") !=
        std::string::npos);
  const std::string located = error_of(edit("\"NTS\":", "\"NTSx\":"));
  CHECK(located.rfind("[rayprobe.benchmark] x.json: benchmark 'bad_test/", 0) ==
        0);  // the file and the benchmark

  CHECK_THROWS_AS(
      gbench::read_benchmark_json(std::string(RAYPROBE_TEST_OUT) + "/no-such-file.json"), io_error);
}

TEST_CASE(
    "the JSON reader reads strings, escapes and Google Benchmark's non-finite words as null") {
  const auto v = detail::parse_json(
      R"({"s": "a\"b\\c\u00e9\ud83d\ude00\n NaN", "n": [NaN, -Infinity, 1.5e3, -0, true, null, Infinity, -NaN]})",
      "", "rayprobe.test");
  REQUIRE(v.is_object());
  CHECK(v.at("s") == "a\"b\\c\xc3\xa9\xf0\x9f\x98\x80\n NaN");  // a word inside a string stays
  const auto& n = v.at("n");
  REQUIRE(n.size() == 8);
  CHECK(n[0].is_null());
  CHECK(n[1].is_null());
  CHECK(n[2].get<double>() == 1500);
  CHECK(n[4].get<bool>());
  CHECK(n[5].is_null());
  CHECK(n[6].is_null());
  CHECK(n[7].is_null());
  CHECK(detail::member_of(v, "missing") == nullptr);
  CHECK(detail::member_of(v, "s") != nullptr);
  // Members keep the file's order (the converted table lists the context's settings so).
  const auto o = detail::parse_json(R"({"z": 1, "a": 2})", "", "rayprobe.test");
  CHECK(o.begin().key() == "z");
}

TEST_CASE("a failed cell is listed with its message, and the other cells still convert") {
  gbench::registration reg;
  reg.family = "fail_json_test";
  gbench::register_matrix(
      {{"f:1"}, {{"bvh", {""}}, {"grid", {""}}}},
      [](const gbench::cell& c) {
        if (c.rsa == "grid") RAYPROBE_THROW(divergence_error("rayprobe.test", "replay 1 diverged"));
        return bench_test::synthetic_row(c.scene, c.spec(), 0.01);
      },
      reg);
  const gbench::conversion c =
      gbench::from_benchmark_json(bench_test::run_json("^fail_json_test/"));
  REQUIRE(c.table.rows.size() == 1);
  CHECK(c.table.rows[0].rsa == "bvh");
  REQUIRE(c.failed.size() == 1);
  CHECK(c.failed[0].find("fail_json_test/f:1/grid") == 0);
  CHECK(c.failed[0].find("replay 1 diverged") != std::string::npos);
}
