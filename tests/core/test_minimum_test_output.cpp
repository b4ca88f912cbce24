#include <catch2/catch.hpp>
#include <rayprobe/method/compare.hpp>
#include <rayprobe/method/consistency.hpp>
#include <rayprobe/method/ideal_pool.hpp>
#include <rayprobe/method/minimum_test_output.hpp>
#include <rayprobe/method/report.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using rayprobe::counter;
using rayprobe::figure_state;
using rayprobe::output_format;
using rayprobe::query_kind;

namespace {

// The hand-made row: TR = 20 s, YAPP = 9, YRUN = 31 -> TMIN_RSA = 0.5 s, TAPP = 4.5 s,
// TR - TAPP = 15.5 s; T_IT = 7.75 s -> YRAT = 0.5.
rayprobe::observations hand_made() {
  rayprobe::observations o;
  o.scene = "hand:1";
  o.rsa = "kdtree";
  o.objects = 1000;
  o.census = rayprobe::census{99, 100, 20, 1500};
  o.counted[rayprobe::issued_counter(query_kind::primary)] = 6000;
  o.counted[rayprobe::hit_counter(query_kind::primary)] = 3000;
  o.counted[rayprobe::issued_counter(query_kind::shadow)] = 4000;
  o.counted[rayprobe::hit_counter(query_kind::shadow)] = 1000;
  o.counted[counter::tests] = 10000;
  o.counted[counter::successes] = 4500;
  o.counted[counter::steps] = 250000;
  o.counted[counter::elementary_steps] = 80000;
  o.counted[counter::empty_steps] = 20000;
  o.TB = {1.25};
  o.TR = {20.0};
  o.TR_MIN = {5.0};
  o.TMIN_RSA = {0.5};
  o.T_IT = {7.75};
  o.TMIN_estimator = "replay-difference";
  o.T_IT_estimator = "per-call";
  o.events["tir"] = 12;
  o.notes.push_back(
      "made by hand, not measured");  // a note: a footnote in the tables, a column in CSV
  return o;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// Compares with tests/data/golden/<name>; RAYPROBE_UPDATE_GOLDEN=1 rewrites the file instead.
void check_golden(const std::string& name, const std::string& text) {
  const std::string path = std::string(RAYPROBE_TEST_DATA) + "/golden/" + name;
  if (const char* u = std::getenv("RAYPROBE_UPDATE_GOLDEN"); u && std::string(u) == "1") {
    std::ofstream(path, std::ios::binary) << text;
    WARN("rewrote " << path);
  }
  const std::string want = slurp(path);
  REQUIRE_FALSE(want.empty());
  CHECK(text == want);
}

}  // namespace

TEST_CASE("published figures give back the times they carry") {
  const auto t = rayprobe::from_published(20.0, 9.0, 31.0);
  CHECK(t.TMIN_RSA == Approx(0.5));
  CHECK(t.TAPP == Approx(4.5));
  CHECK(t.TR_minus_TAPP == Approx(15.5));
}

TEST_CASE("a hand-made row is computed by the formulas of docs/method.md") {
  const auto r = rayprobe::compute(hand_made());
  CHECK(r.N.value() == 1000);
  CHECK(r.NRAYS.value() == 10000);
  CHECK(r.rSI.value() == Approx(0.4));
  CHECK(r.NG.value() == 99);
  CHECK(r.NE.value() == 100);
  CHECK(r.NEE.value() == 20);
  CHECK(r.NER.value() == 1500);
  CHECK(r.rITM.value() == Approx(2.5));  // 10000 tests / 4000 hitting queries
  CHECK(r.NTS.value() == Approx(25));
  CHECK(r.NETS.value() == Approx(8));
  CHECK(r.NEETS.value() == Approx(2));
  CHECK(r.TB.value() == Approx(1.25));
  CHECK(r.TR.value() == Approx(20));
  CHECK(r.TMIN_RSA.value() == Approx(0.5));
  CHECK(r.TAPP.value() == Approx(4.5));
  CHECK(r.YAPP.value() == Approx(9));
  CHECK(r.YRUN.value() == Approx(31));
  CHECK(r.YRAT.value() == Approx(0.5));
  // TMIN_RSA = TR / (YAPP + YRUN) round-trips
  CHECK(r.TR.value() / (r.YAPP.value() + r.YRUN.value()) == Approx(r.TMIN_RSA.value()));
  CHECK(r.YRUN.estimator() == "replay-difference");
  CHECK(r.YRAT.estimator() == "per-call");
  CHECK_FALSE(r.TR.flagged());
}

TEST_CASE("undefined and not observable are values, never 0 or inf") {
  SECTION("no query hits: rITM, YAPP and YRUN undefined") {
    auto o = hand_made();
    o.counted[rayprobe::hit_counter(query_kind::primary)] = 0;
    o.counted[rayprobe::hit_counter(query_kind::shadow)] = 0;
    o.TMIN_RSA = {0.0};
    o.TR_MIN = {4.5};
    const auto r = rayprobe::compute(o);
    CHECK(r.rITM.state() == figure_state::undefined);
    CHECK(r.rITM.reason() == "no query hits an object");
    CHECK(r.YRUN.state() == figure_state::undefined);
    CHECK(r.YAPP.state() == figure_state::undefined);
    CHECK(r.YRUN.reason().find("no query hits") != std::string::npos);
    CHECK(std::isnan(r.YRUN.value()));
    CHECK(r.rSI.value() == 0);
    const std::string text =
        rayprobe::render(rayprobe::result_table{"t", {}, {r}}, output_format::text);
    CHECK(text.find("undef") != std::string::npos);
    CHECK(text.find("inf") == std::string::npos);
    const std::string json =
        rayprobe::render(rayprobe::result_table{"t", {}, {r}}, output_format::json);
    CHECK(json.find("\"rITM\": null") != std::string::npos);
    CHECK(json.find("\"rITM_status\": \"undefined\"") != std::string::npos);
  }
  SECTION("a black box: S and the counts it hides are not observable") {
    auto o = hand_made();
    o.census.reset();
    o.census_reason = "Embree's BVH is a black box";
    o.steps_observable = false;
    o.tests_observable = false;
    const auto r = rayprobe::compute(o);
    for (const auto* f : {&r.NG, &r.NE, &r.NEE, &r.NER}) {
      CHECK(f->state() == figure_state::not_observable);
      CHECK(f->reason() == "Embree's BVH is a black box");
    }
    CHECK(r.NTS.state() == figure_state::not_observable);
    CHECK(r.rITM.state() == figure_state::not_observable);
    CHECK(r.YRAT.state() == figure_state::not_observable);
    CHECK(r.YRUN.value() == Approx(31));  // still measured through record/replay
    const std::string md =
        rayprobe::render(rayprobe::result_table{"t", {}, {r}}, output_format::markdown);
    CHECK(md.find("n/o") != std::string::npos);
    CHECK(md.find("Embree's BVH is a black box") != std::string::npos);
    const std::string csv =
        rayprobe::render(rayprobe::result_table{"t", {}, {r}}, output_format::csv);
    CHECK(csv.find("not_observable") != std::string::npos);
  }
  SECTION("no queries at all") {
    rayprobe::observations o;
    o.scene = "empty";
    const auto r = rayprobe::compute(o);
    CHECK(r.NRAYS.value() == 0);
    CHECK(r.rSI.state() == figure_state::undefined);
    CHECK(r.NTS.state() == figure_state::undefined);
    CHECK(r.TR.state() == figure_state::undefined);
  }
}

TEST_CASE("repeats give spreads, paired Y figures, and flags when too uncertain") {
  auto o = hand_made();
  o.TR = {20.0, 21.0, 19.0};
  o.TR_MIN = {5.0, 5.0, 5.0};
  o.TMIN_RSA = {0.5, 0.5, 0.5};
  o.T_IT = {7.75, 7.75, 7.75};
  auto r = rayprobe::compute(o);
  CHECK(r.TR.value() == Approx(20));
  CHECK(r.TR.spread_of().min == 19);
  CHECK(r.TR.spread_of().max == 21);
  CHECK(r.TR.spread_of().repeats == 3);
  CHECK(r.TR.spread_of().cv == Approx(0.05));
  CHECK_FALSE(r.TR.flagged());  // 5.0% is not above the default 5%
  CHECK(r.YRUN.value() == Approx(31));
  CHECK(r.YRUN.spread_of().min == Approx(29));
  CHECK(r.YRUN.spread_of().max == Approx(33));

  o.TR = {20.0, 26.0, 14.0};
  r = rayprobe::compute(o);
  CHECK(r.TR.flagged());
  CHECK(r.TR.flag().find("too uncertain to rank") != std::string::npos);
  CHECK(r.YRUN.flagged());
  const std::string text =
      rayprobe::render(rayprobe::result_table{"t", {}, {r}}, output_format::text);
  CHECK(text.find("20.0!") != std::string::npos);
  CHECK(text.find("! hand:1 / kdtree TR: spread CV 30.0%") != std::string::npos);

  o = hand_made();
  o.TMIN_RSA = {6.0};  // the estimator overstates TMIN_RSA: TAPP < 0
  r = rayprobe::compute(o);
  CHECK(r.TAPP.flagged());
  o = hand_made();
  o.T_IT = {30.0};
  r = rayprobe::compute(o);
  CHECK(r.YRAT.flagged());
  o = hand_made();  // T_IT's estimator says it is uncertain: YRAT carries it
  CHECK_FALSE(rayprobe::compute(o).YRAT.flagged());
  o.T_IT_flags = {"the timers' reads made 90% of the timed intervals"};
  r = rayprobe::compute(o);
  CHECK(r.YRAT.flagged());
  CHECK(r.YRAT.flag().find("reads made 90%") != std::string::npos);
  CHECK_FALSE(r.YRUN.flagged());
}

TEST_CASE(
    "the fastest repeat summarises each time, and TAPP and the ratios come from the fastest "
    "times") {
  auto o = hand_made();
  o.TR = {21.0, 20.0, 26.0};     // fastest 20
  o.TR_MIN = {5.5, 7.0, 5.0};    // fastest 5
  o.TMIN_RSA = {0.6, 0.5, 0.9};  // fastest 0.5
  o.T_IT = {8.0, 7.75, 9.0};     // fastest 7.75
  const auto med = rayprobe::compute(o);
  o.summary = rayprobe::repeat_summary::fastest;
  const auto fast = rayprobe::compute(o);
  // From the fastest times: the hand-made row's figures.
  CHECK(fast.TR.value() == 20);
  CHECK(fast.TMIN_RSA.value() == Approx(0.5));
  CHECK(fast.TAPP.value() == Approx(4.5));
  CHECK(fast.YAPP.value() == Approx(9));
  CHECK(fast.YRUN.value() == Approx(31));
  CHECK(fast.YRAT.value() == Approx(0.5));
  // The median of each figure's own repeats: TAPP per repeat 4.9, 6.5, 4.1; YAPP 8.17, 13, 4.56.
  CHECK(med.TR.value() == 21);
  CHECK(med.TMIN_RSA.value() == Approx(0.6));
  CHECK(med.TAPP.value() == Approx(4.9));
  CHECK(med.YAPP.value() == Approx(4.9 / 0.6));
  // Both keep the per-repeat samples in repeat order, and so the same spreads.
  CHECK(fast.TR.samples() == std::vector<double>{21.0, 20.0, 26.0});
  REQUIRE(fast.TAPP.samples().size() == 3);
  CHECK(fast.TAPP.samples()[1] == Approx(6.5));
  CHECK(fast.TAPP.spread_of().min == Approx(4.1));
  CHECK(fast.TAPP.spread_of().max == Approx(6.5));
  for (auto m : {&rayprobe::minimum_test_output::TR, &rayprobe::minimum_test_output::TAPP,
                 &rayprobe::minimum_test_output::YAPP, &rayprobe::minimum_test_output::YRUN,
                 &rayprobe::minimum_test_output::YRAT}) {
    CHECK((fast.*m).spread_of().cv == Approx((med.*m).spread_of().cv));
    CHECK((fast.*m).samples() == (med.*m).samples());
    CHECK((fast.*m).flagged() == (med.*m).flagged());
  }
  // The JSON carries the samples.
  const std::string json =
      rayprobe::render(rayprobe::result_table{"t", {}, {fast}}, output_format::json);
  CHECK(json.find("\"samples\"") != std::string::npos);
}

TEST_CASE("every renderer's output for the hand-made table (golden files)") {
  auto second = hand_made();
  second.scene = "hand:2";
  second.TR = {30.0};
  second.TR_MIN = {6.0};
  second.TMIN_RSA = {1.0};
  second.T_IT = {12.0};
  second.counted[counter::tests] = 12000;
  auto third = hand_made();
  third.scene = "no_hits";
  third.counted[rayprobe::hit_counter(query_kind::primary)] = 0;
  third.counted[rayprobe::hit_counter(query_kind::shadow)] = 0;
  third.TMIN_RSA = {0.0};
  rayprobe::result_table t{
      "Minimum test output (hand-made)",
      {{"TP", "hand-made"}, {"machine", "none"}},
      {rayprobe::compute(hand_made()), rayprobe::compute(second), rayprobe::compute(third)}};
  check_golden("hand_made.txt", rayprobe::render(t, output_format::text));
  check_golden("hand_made.md", rayprobe::render(t, output_format::markdown));
  check_golden("hand_made.csv", rayprobe::render(t, output_format::csv));
  check_golden("hand_made.json", rayprobe::render(t, output_format::json));
  check_golden("hand_made.tex", rayprobe::render(t, output_format::latex));
  const std::string text = rayprobe::render(t, output_format::text);
  CHECK(text.find("Average") != std::string::npos);
  CHECK(text.find("Variance") != std::string::npos);
  // CSV: every time figure's estimator and spread, and the summary rows, exact.
  const std::string csv = rayprobe::render(t, output_format::csv);
  CHECK(csv.find(",TR_estimator,TR_min,TR_max,TR_cv,") != std::string::npos);
  CHECK(csv.find("\nAverage,,1000,99,100,20,1500,2.75,") != std::string::npos);
  CHECK(csv.find("\nVariance,,0,0,0,0,0,0.125,") != std::string::npos);
}

TEST_CASE("comparison of two RSAs by section 7 of docs/method.md") {
  const auto a = rayprobe::compute(hand_made());
  auto ob = hand_made();
  ob.rsa = "grid";
  ob.census = rayprobe::census{0, 1000, 600, 3000};
  ob.TR = {35.0};
  ob.TR_MIN = {5.0};
  ob.T_IT = {15.25};
  ob.counted[counter::tests] = 20000;
  const auto b = rayprobe::compute(ob);
  const auto c = rayprobe::compare(a, b);
  auto entry = [&](const std::string& key) -> const rayprobe::comparison_entry& {
    for (const auto& e : c.entries)
      if (e.key == key) return e;
    FAIL("no entry " << key);
    return c.entries.front();
  };
  CHECK(entry("NG+NE").a.value() == 199);
  CHECK(entry("NG+NE").b.value() == 1000);
  CHECK(entry("NG+NE").ratio.value() == Approx(0.199));
  CHECK(entry("NG/NE").b.value() == 0);
  CHECK(entry("NEE/NE").b.value() == Approx(0.6));
  CHECK(entry("TR-TAPP").a.value() == Approx(15.5));
  CHECK(entry("TR-TAPP").b.value() == Approx(30.5));
  CHECK(entry("YRUN").b.value() == Approx(61));
  CHECK(entry("YRUN*YRAT").a.value() == Approx(15.5));
  CHECK(entry("YRUN*(1-YRAT)").a.value() == Approx(15.5));
  CHECK(entry("YRUN*YRAT").b.value() == Approx(61 * 0.5));
  CHECK(entry("rITM").ratio.value() == Approx(0.5));
  CHECK(entry("NEETS/NETS").a.value() == Approx(0.25));
  CHECK(entry("TB/TMIN_RSA").a.value() == Approx(2.5));
  check_golden("compare.txt", rayprobe::render({c}, output_format::text));
  check_golden("compare.json", rayprobe::render({c}, output_format::json));
  // NG / NE of a black box cannot be compared
  auto ob2 = ob;
  ob2.census.reset();
  const auto c2 = rayprobe::compare(a, rayprobe::compute(ob2));
  CHECK(c2.entries[0].ratio.state() == figure_state::not_observable);
}

TEST_CASE("output format names") {
  CHECK(rayprobe::parse_output_format("md") == output_format::markdown);
  CHECK(rayprobe::parse_output_format("latex") == output_format::latex);
  CHECK_THROWS_WITH(rayprobe::parse_output_format("xml"),
                    "[rayprobe.report] unknown output format 'xml' (expected text, markdown, csv, "
                    "json or latex)");
}

TEST_CASE(
    "YAPP of RSAs on one scene: agreement, disagreement beyond the repeats' spread, and a run too "
    "noisy to check") {
  using rayprobe::figure;
  using rayprobe::yapp_disagreement;
  const figure a = figure::of_samples({2.00, 2.02, 2.04});
  const figure close = figure::of_samples({2.05, 2.07, 2.09});  // median 2.5% above a's
  const figure apart = figure::of_samples({2.30, 2.32, 2.35});  // 14.9% above, ranges disjoint
  const figure noisy = figure::of_samples({1.90, 2.40, 2.60});  // 18.8% above, range overlaps a's
  CHECK(yapp_disagreement({&a, &close}).empty());
  CHECK(yapp_disagreement({&a}).empty());
  const std::string beyond = yapp_disagreement({&a, &close, &apart});
  CHECK(beyond.find("differs by 14.9%") != std::string::npos);
  CHECK(beyond.find("beyond the spread") != std::string::npos);
  const std::string within = yapp_disagreement({&noisy, &a});
  CHECK(within.find("differs by 18.8%") != std::string::npos);
  CHECK(within.find("too noisy to check") != std::string::npos);
  const figure one = figure::of(2.02), other = figure::of(2.40);
  CHECK(yapp_disagreement({&one, &other}).find("no spread to judge by") != std::string::npos);
  const figure none = figure::undefined("no query hits an object");
  CHECK(yapp_disagreement({&none, &a}).empty());
  const std::string strict = yapp_disagreement({&a, &close}, 0.01);
  CHECK(strict.find("differs by 2.5%") != std::string::npos);
  CHECK(strict.find("beyond the spread of the repeats (a difference between the RSAs' replays, or "
                    "the machine's speed drifting") != std::string::npos);
  CHECK(strict.find("(target: within 1%)") != std::string::npos);
  // Identical recordings leave only the machine beyond the spreads; differing ones name themselves.
  using rayprobe::replays_known;
  const std::string same = yapp_disagreement({&a, &apart}, 0.05, replays_known::same);
  CHECK(same.find("beyond the spread of the repeats: the machine's speed drifted between their "
                  "experiments") != std::string::npos);
  CHECK(same.find("their recordings are identical, so every replay makes the same tests") !=
        std::string::npos);
  CHECK(same.find("a difference between the RSAs' replays") == std::string::npos);
  const std::string noisy_same = yapp_disagreement({&noisy, &a}, 0.05, replays_known::same);
  CHECK(noisy_same.find("too noisy to check; their recordings are identical") != std::string::npos);
  const std::string differ = yapp_disagreement({&a, &apart}, 0.05, replays_known::differ);
  CHECK(differ.find("their recordings differ, so their replays test other objects") !=
        std::string::npos);
  CHECK(yapp_disagreement({&a, &close}, 0.05, replays_known::same).empty());
}

TEST_CASE(
    "pool_ideal: each repeat's TMIN_RSA and TAPP become the median over the RSAs' identical "
    "replays") {
  rayprobe::observations a, b, c;
  a.TR_MIN = {10, 11};
  a.TMIN_RSA = {1, 2};
  b.TR_MIN = {12, 13};
  b.TMIN_RSA = {2, 2};
  c.TR_MIN = {30, 12};
  c.TMIN_RSA = {4, 1};
  rayprobe::pool_ideal({&a, &b, &c});
  // repeat 0: TMIN_RSA median(1, 2, 4) = 2, TAPP median(9, 10, 26) = 10; repeat 1: 2 and median(9,
  // 11, 11) = 11
  for (const auto* o : {&a, &b, &c}) {
    CHECK(o->TMIN_RSA == std::vector<double>{2, 2});
    CHECK(o->TR_MIN == std::vector<double>{12, 13});
    REQUIRE(o->notes.size() == 1);
    CHECK(o->notes[0].find("pooled over the identical replays of 3 RSAs") != std::string::npos);
  }
  CHECK(c.own_samples.at("TR_MIN") == std::vector<double>{30, 12});
  CHECK(c.own_samples.at("TMIN_RSA") == std::vector<double>{4, 1});
  rayprobe::observations alone;
  alone.TR_MIN = {5};
  alone.TMIN_RSA = {1};
  rayprobe::pool_ideal({&alone});  // one RSA: nothing to pool
  CHECK(alone.own_samples.empty());
  CHECK(alone.notes.empty());
  rayprobe::observations shorter;
  shorter.TR_MIN = {5};
  shorter.TMIN_RSA = {1};
  CHECK_THROWS_AS(rayprobe::pool_ideal({&a, &shorter}), rayprobe::usage_error);
}
