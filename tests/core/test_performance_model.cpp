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
