#include <catch2/catch.hpp>
#include <rayprobe/method/performance_model.hpp>

namespace {
// A row whose TR follows eq. 2 exactly: tests per query nit (a share s of them successful), steps
// per query nts, NRAYS n; costs C_succ, C_fail, C_TS; TAPP fixed.
rayprobe::minimum_test_output row(const char* scene, double nit, double s, double nts, double n,
                                  double c_succ, double c_fail, double c_ts, double tapp) {
  rayprobe::minimum_test_output r;
  r.scene = scene;
  const double rsi = 0.5;
  r.NRAYS = rayprobe::figure::of(n);
  r.rSI = rayprobe::figure::of(rsi);
  r.rITM = rayprobe::figure::of(nit / rsi);
  r.NTS = rayprobe::figure::of(nts);
  r.TAPP = rayprobe::figure::of(tapp);
  r.TR = rayprobe::figure::of((nit * s * c_succ + nit * (1 - s) * c_fail + nts * c_ts) * n + tapp);
  r.TR.with_spread({0, 0, 0.01, 5});
  rayprobe::counts c;
  c[rayprobe::counter::tests] = static_cast<std::uint64_t>(nit * n);
  c[rayprobe::counter::successes] = static_cast<std::uint64_t>(nit * s * n);
  r.invariants = c;
  return r;
}
}  // namespace

TEST_CASE("eq. 1 recovers the costs when tests cost the same whether they succeed or not") {
  std::vector<rayprobe::minimum_test_output> rows{
      row("a", 3, 0.2, 20, 1e6, 30e-9, 30e-9, 5e-9, 1.0),
      row("b", 8, 0.1, 12, 2e6, 30e-9, 30e-9, 5e-9, 2.0),
      row("c", 2, 0.5, 40, 5e5, 30e-9, 30e-9, 5e-9, 0.5)};
  const auto f = rayprobe::fit_costs(rows);
  REQUIRE(f.valid());
  CHECK(f.model == "eq. 1");
  CHECK(f.C_IT == Approx(30e-9).epsilon(1e-3));
  CHECK(f.C_TS == Approx(5e-9).epsilon(1e-3));
  CHECK(f.max_abs_error < 0.01);
  CHECK(f.noise == Approx(0.01));
}

TEST_CASE("eq. 2 is used only where eq. 1 explains the times worse than the noise") {
  std::vector<rayprobe::minimum_test_output> rows{
      row("a", 3, 0.1, 20, 1e6, 80e-9, 10e-9, 5e-9, 1.0),
      row("b", 8, 0.6, 12, 2e6, 80e-9, 10e-9, 5e-9, 2.0),
      row("c", 2, 0.9, 40, 5e5, 80e-9, 10e-9, 5e-9, 0.5),
      row("d", 5, 0.3, 25, 1e6, 80e-9, 10e-9, 5e-9, 1.0)};
  const auto f = rayprobe::fit_costs(rows);
  REQUIRE(f.valid());
  CHECK(f.model == "eq. 2");
  CHECK(f.C_succ == Approx(80e-9).epsilon(1e-2));
  CHECK(f.C_fail == Approx(10e-9).epsilon(1e-2));
  CHECK(f.C_TS == Approx(5e-9).epsilon(1e-2));
  CHECK(f.max_abs_error < 0.005);
}

TEST_CASE("no fit from too few or incomplete rows") {
  CHECK_FALSE(rayprobe::fit_costs({}).valid());
  auto r = row("a", 3, 0.2, 20, 1e6, 30e-9, 30e-9, 5e-9, 1.0);
  CHECK_FALSE(rayprobe::fit_costs({r}).valid());
  auto u = r;
  u.NTS = rayprobe::figure::not_observable("black box");
  CHECK(rayprobe::fit_costs({r, u}).why_not.find("at least 2 rows") != std::string::npos);
}

TEST_CASE("a fit with a negative cost is refused") {
  // TR falls as tests rise: no non-negative costs explain it
  std::vector<rayprobe::minimum_test_output> rows{
      row("a", 1, 0.2, 10, 1e6, 30e-9, 30e-9, 5e-9, 1.0),
      row("b", 9, 0.2, 10, 1e6, 30e-9, 30e-9, 5e-9, 1.0)};
  rows[1].TR = rayprobe::figure::of(rows[0].TR.value() * 0.5);
  const auto f = rayprobe::fit_costs(rows);
  CHECK_FALSE(f.valid());
  CHECK(f.why_not.find("negative") != std::string::npos);
}

namespace {
// A row for explain_times: per query nts steps (nets of them elementary), a measured test time tit
// per query, and a true cost of c_ts per step, c_q per query and c_test per test beyond tit (N̄IT =
// tit / 10 ns); NRAYS 10^6, TAPP 0.5 s.
rayprobe::minimum_test_output timed_row(const char* scene, double nts, double nets, double tit,
                                        double c_ts, double c_q, double c_test = 0) {
  const double n = 1e6;
  rayprobe::minimum_test_output r;
  r.scene = scene;
  r.NRAYS = rayprobe::figure::of(n);
  r.rSI = rayprobe::figure::of(0.5);
  r.rITM = rayprobe::figure::of(tit / 10e-9 / 0.5);  // N̄IT = tit / 10 ns
  r.NTS = rayprobe::figure::of(nts);
  r.NETS = rayprobe::figure::of(nets);
  r.NEETS = rayprobe::figure::of(nets / 4);
  r.NG = rayprobe::figure::of(1000);
  r.NE = rayprobe::figure::of(1001);
  const double y = tit + nts * c_ts + c_q + tit / 10e-9 * c_test;
  r.TAPP = rayprobe::figure::of(0.5);
  r.TR = rayprobe::figure::of(y * n + 0.5);
  r.TR.with_spread({0, 0, 0.002, 5});
  r.YRAT = rayprobe::figure::of(tit / y);
  return r;
}
}  // namespace

TEST_CASE("explain_times: eq. 1 with the measured test time predicts each scene from the others") {
  std::vector<rayprobe::minimum_test_output> rows{
      timed_row("a", 20, 3, 40e-9, 5e-9, 0), timed_row("b", 12, 2, 90e-9, 5e-9, 0),
      timed_row("c", 40, 9, 30e-9, 5e-9, 0), timed_row("d", 25, 4, 60e-9, 5e-9, 0)};
  const rayprobe::scene_model m = rayprobe::explain_times(rows);
  REQUIRE(m.valid());
  CHECK(m.measured_tests);
  REQUIRE(m.terms == std::vector<rayprobe::model_term>{rayprobe::model_term::steps});
  CHECK(m.costs[0] == Approx(5e-9).epsilon(1e-6));
  REQUIRE(m.scenes.size() == 4);
  CHECK(m.scenes[1].scene == "b");
  CHECK(m.scenes[1].measured == Approx((90e-9 + 60e-9) * 1e6));
  CHECK(m.scenes[1].tests == Approx(90e-9 * 1e6));
  CHECK(m.max_abs_error < 1e-6);
  for (const auto& s : m.scenes) CHECK_FALSE(s.tests_uncertain);
  // A row whose YRAT is flagged (its T_IT uncertain) is predicted alike, and says so.
  rows[2].YRAT.with_flag("the timers' reads made 90% of the timed intervals");
  const rayprobe::scene_model f = rayprobe::explain_times(rows);
  REQUIRE(f.scenes.size() == 4);
  CHECK(f.scenes[2].tests_uncertain);
  CHECK_FALSE(f.scenes[1].tests_uncertain);
  CHECK(f.scenes[2].predicted == Approx(m.scenes[2].predicted));
  // The noise is the CV of TR − TAPP: TR's CV scaled by TR / (TR − TAPP), the median of the rows'
  // (here scene b's: TR 0.65 s, TR − TAPP 0.15 s).
  CHECK(m.noise == Approx(0.002 * 0.65 / 0.15));
}

TEST_CASE("explain_times: a term is added where it lowers the held-out error beyond the noise") {
  // A fixed 30 ns per query that steps alone cannot explain.
  std::vector<rayprobe::minimum_test_output> rows{
      timed_row("a", 20, 3, 40e-9, 5e-9, 30e-9), timed_row("b", 6, 2, 20e-9, 5e-9, 30e-9),
      timed_row("c", 40, 9, 30e-9, 5e-9, 30e-9), timed_row("d", 25, 4, 60e-9, 5e-9, 30e-9),
      timed_row("e", 3, 1, 10e-9, 5e-9, 30e-9)};
  const rayprobe::scene_model m = rayprobe::explain_times(rows);
  REQUIRE(m.valid());
  REQUIRE(m.terms.size() == 2);
  CHECK(m.terms[1] == rayprobe::model_term::per_query);
  CHECK(m.costs[0] == Approx(5e-9).epsilon(1e-6));
  CHECK(m.costs[1] == Approx(30e-9).epsilon(1e-6));
  CHECK(m.max_abs_error < 1e-6);
  // The first set tried was steps alone, and it erred beyond the noise.
  REQUIRE(!m.tried.empty());
  CHECK(m.tried[0].first == "measured T_IT + steps");
  CHECK(m.tried[0].second > 0.05);
}

TEST_CASE("explain_times: a cost per test beyond the measured T_IT is a term where it is needed") {
  // 4 ns per test that the timers did not see.
  std::vector<rayprobe::minimum_test_output> rows{
      timed_row("a", 20, 2, 40e-9, 5e-9, 0, 4e-9), timed_row("b", 12, 2, 90e-9, 5e-9, 0, 4e-9),
      timed_row("c", 40, 2, 30e-9, 5e-9, 0, 4e-9), timed_row("d", 25, 2, 60e-9, 5e-9, 0, 4e-9),
      timed_row("e", 8, 2, 150e-9, 5e-9, 0, 4e-9)};
  const rayprobe::scene_model m = rayprobe::explain_times(rows);
  REQUIRE(m.valid());
  REQUIRE(m.terms.size() == 2);
  CHECK(m.terms[1] == rayprobe::model_term::tests);
  CHECK(m.costs[0] == Approx(5e-9).epsilon(1e-6));
  CHECK(m.costs[1] == Approx(4e-9).epsilon(1e-6));
  CHECK(m.max_abs_error < 1e-6);
}

TEST_CASE("explain_times: a scene's error is a prediction from the other scenes, not a residual") {
  std::vector<rayprobe::minimum_test_output> rows{
      timed_row("a", 20, 3, 40e-9, 5e-9, 0), timed_row("b", 12, 2, 90e-9, 5e-9, 0),
      timed_row("c", 40, 9, 30e-9, 5e-9, 0), timed_row("d", 25, 4, 60e-9, 5e-9, 0),
      timed_row("slow", 30, 5, 50e-9, 10e-9, 0)};  // its steps cost twice as much
  const rayprobe::scene_model m = rayprobe::explain_times(rows);
  REQUIRE(m.valid());
  REQUIRE(m.scenes.size() == 5);
  // Predicted at 5 ns per step: (50 + 150) / (50 + 300) − 1 = −43%.
  CHECK(m.scenes[4].error == Approx(200.0 / 350.0 - 1).margin(0.02));
  CHECK(m.max_abs_error == Approx(std::fabs(m.scenes[4].error)));
  // The other scenes are predicted with the slow scene among the fitted ones: they err too.
  CHECK(m.scenes[0].error > 0.01);
}

TEST_CASE(
    "explain_times: without a measured T_IT the test cost is fitted, and too few rows give none") {
  std::vector<rayprobe::minimum_test_output> rows{
      timed_row("a", 20, 3, 40e-9, 5e-9, 0), timed_row("b", 12, 2, 90e-9, 5e-9, 0),
      timed_row("c", 40, 9, 30e-9, 5e-9, 0), timed_row("d", 25, 4, 60e-9, 5e-9, 0)};
  for (auto& r : rows) r.YRAT = rayprobe::figure::not_observable("no timers");
  const rayprobe::scene_model m = rayprobe::explain_times(rows);
  REQUIRE(m.valid());
  CHECK_FALSE(m.measured_tests);
  REQUIRE(m.terms.size() >= 2);
  CHECK(m.terms[0] == rayprobe::model_term::tests);
  CHECK(m.terms[1] == rayprobe::model_term::steps);
  CHECK(m.costs[0] == Approx(10e-9).epsilon(1e-6));
  CHECK(m.costs[1] == Approx(5e-9).epsilon(1e-6));
  CHECK(m.scenes[0].tests == Approx(40e-9 * 1e6));
  for (const auto& s : m.scenes) CHECK_FALSE(s.tests_uncertain);  // no measured T_IT to doubt

  rows.resize(2);
  const rayprobe::scene_model few = rayprobe::explain_times(rows);
  CHECK_FALSE(few.valid());
  CHECK(few.why_not.find("at least 3 rows") != std::string::npos);
}
