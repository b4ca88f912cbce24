// The regimes of the estimator study (examples/estimator_study) where an estimator of TMIN_RSA
// fails, and what the minimum test output must say there: the flags and the undefined figures.
// Small runs, no timed assertions: the synthetic workload's counts are exact, and the
// protocol-level cases feed the protocol fixed times. The last two cases guard the fixes of two
// gaps the study found (docs/estimators.md, changes 3 and 4).

#include <catch2/catch.hpp>
#include <rayprobe/scene/spd/spd.hpp>
#include <rayprobe/tp/experiment.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "../../examples/estimator_study/workload.hpp"

namespace {

using rayprobe::study::workload;

workload small(const char* name) {
  workload w;
  w.name = name;
  w.queries = 400;
  w.app = 4;
  w.test = 4;
  w.fail = 2;
  w.steps = 2;
  w.objects = 16;
  return w;
}

bool has(const std::string& text, const char* part) { return text.find(part) != std::string::npos; }

// An experiment whose runs return fixed times: `hits` of 100 primary queries hit, each repeat's
// TMIN_RSA from `tmin`, TR 10 ms, TR_MIN 8 ms; T_IT from a cost model of 2 × TMIN_RSA.
rayprobe::minimum_test_output fixed_run(std::uint32_t hits, std::vector<double> tmin) {
  rayprobe::experiment e;
  e.scene = "fixed";
  e.rsa = "fixed";
  e.objects = 10;
  e.TMIN_estimator = "fixed";
  e.T_IT_estimator = "cost-model";
  rayprobe::counts inv;
  inv[rayprobe::issued_counter(rayprobe::query_kind::primary)] = 100;
  inv[rayprobe::hit_counter(rayprobe::query_kind::primary)] = hits;
  e.counted_run = [&] {
    for (std::uint32_t i = 0; i < 100; ++i) {
      rayprobe::query_counts c;
      c.test(i < hits);
      rayprobe::commit(rayprobe::query_kind::primary, i < hits, c);
    }
    return inv;
  };
  e.timed_run = [] { return rayprobe::timed_times{0.010, -1}; };
  std::size_t k = 0;
  e.replay_run = [&] {
    rayprobe::replay_times t;
    t.TR_MIN = 0.008;
    t.TMIN_RSA = tmin[k++ % tmin.size()];
    t.invariants = inv;
    return t;
  };
  e.t_it_model = [](const rayprobe::counts&, double m) { return m > 0 ? 2 * m : -1.0; };
  rayprobe::protocol_settings p;
  p.repeats = static_cast<int>(tmin.size());
  return rayprobe::run_experiment(e, p);
}

}  // namespace

TEST_CASE("estimator regimes: no hits leaves rITM, YAPP, YRUN and YRAT undefined with the reason") {
  workload w = small("no-hits");
  w.hit_rate = 0;
  for (const char* est : {"per-call", "sampled:4", "per-call:fenced"}) {
    CAPTURE(est);
    const auto res = rayprobe::study::run(w, est, 2);
    const auto& r = res.row;
    CHECK(r.NRAYS.value() == 400);
    CHECK(r.rSI.value() == 0);
    CHECK_FALSE(r.rITM.has_value());
    CHECK(r.rITM.reason() == "no query hits an object");
    REQUIRE(r.TMIN_RSA.has_value());
    CHECK(r.TMIN_RSA.value() == 0);  // nothing timed: exactly zero, never a division by it
    CHECK_FALSE(r.YRUN.has_value());
    CHECK(has(r.YRUN.reason(), "no query hits"));
    CHECK_FALSE(r.YAPP.has_value());
    CHECK_FALSE(r.YRAT.has_value());
    CHECK(has(r.YRAT.reason(), "needs TMIN_RSA > 0"));
    CHECK(r.TAPP.has_value());  // TAPP = TR_MIN: the whole replay is the application
  }
}

TEST_CASE("estimator regimes: the synthetic workload's counts are exact") {
  workload w = small("counts");
  w.hit_rate = 0.5;
  const auto res = rayprobe::study::run(w, "batch", 2);
  const auto& r = res.row;
  const auto t = rayprobe::study::true_costs(w);
  CHECK(r.NRAYS.value() == 400);
  CHECK(r.rSI.value() == Approx(static_cast<double>(t.hits) / 400));
  CHECK(t.hits > 100);
  CHECK(t.hits < 300);
  // rITM = (failing tests + one successful test per hit) / hits
  CHECK(r.rITM.value() ==
        Approx((3.0 * 400 + static_cast<double>(t.hits)) / static_cast<double>(t.hits)));
  CHECK(r.NTS.value() == Approx(2.0));
  CHECK(res.costs.bare.size() == 2);
  CHECK(res.costs.extra.size() == 2);
  CHECK(r.TMIN_RSA.estimator() == "batch");
  CHECK(r.YRAT.estimator() == "cost-model");
}

TEST_CASE(
    "estimator regimes: a spread beyond max_cv flags TMIN_RSA and every figure made from it") {
  // heavy machine noise, or a whole-run difference when TAPP >> TMIN_RSA: repeats disagree
  const auto r = fixed_run(50, {1e-3, 2e-3, 0.5e-3});
  CHECK(r.TMIN_RSA.flagged());
  CHECK(has(r.TMIN_RSA.flag(), "too uncertain to rank"));
  CHECK(r.TAPP.flagged());
  CHECK(r.YRUN.flagged());
  CHECK(r.YAPP.flagged());
  const auto quiet = fixed_run(50, {1e-3, 1e-3, 1e-3});
  CHECK_FALSE(quiet.TMIN_RSA.flagged());
  CHECK_FALSE(quiet.YRUN.flagged());
  CHECK(quiet.YRUN.value() == Approx((0.010 - 0.007) / 1e-3));
}

TEST_CASE(
    "estimator regimes: a noise-level difference (median TMIN_RSA <= 0) leaves YRUN undefined, not "
    "inf") {
  const auto r = fixed_run(50, {-2e-4, 1e-4, -1e-4});
  REQUIRE(r.TMIN_RSA.has_value());
  CHECK(r.TMIN_RSA.value() < 0);
  CHECK_FALSE(r.YRUN.has_value());
  CHECK(has(r.YRUN.reason(), "not positive"));
  CHECK_FALSE(r.YAPP.has_value());
  CHECK_FALSE(r.YRAT.has_value());
  CHECK(has(r.YRAT.reason(), "needs TMIN_RSA > 0"));
}

TEST_CASE("estimator regimes: no hits leaves YRUN undefined whatever the estimator measured") {
  // The batch estimator re-times an empty batch (two clock reads, tens of ns) and the whole-run
  // difference measures noise: TMIN_RSA > 0 without a single test, which made YRUN a huge number.
  // By definition TMIN_RSA = C_succ · NRAYS · rSI = 0 when nothing is hit.
  const auto r = fixed_run(0, {3e-8, 2e-8, 3e-8});
  CHECK_FALSE(r.rITM.has_value());
  CHECK_FALSE(r.YRUN.has_value());
  CHECK_FALSE(r.YAPP.has_value());
}

TEST_CASE(
    "estimator regimes: sampled:K with fewer tests than K does not report TMIN_RSA = 0 as a "
    "value") {
  // With fewer tests than K a sampler that waits K tests times none, and the estimate was a
  // measured-looking, unflagged 0 s although queries hit. It must be undefined or flagged.
  const auto s = rayprobe::scene::spd::generate("balls", 1);
  const auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
  rayprobe::tp::experiment_settings st;
  st.tp.resolution = 8;
  st.repeats = 2;
  st.estimator = rayprobe::tp::parse_spd_tmin_estimator("sampled:1000000");
  const auto r = rayprobe::tp::run_spd_experiment(s, p, "bvh", st).row;
  REQUIRE(r.rSI.value() > 0);
  CHECK((!r.TMIN_RSA.has_value() || r.TMIN_RSA.flagged()));
}

TEST_CASE(
    "estimator regimes: the Y figures hold the truth on 1 and 2 threads, every time on one base",
    "[threads][serial]") {
  // The known costs of the synthetic workload give the true YAPP, YRUN and YRAT. Timed in CPU
  // time summed over the threads, a run on two threads must give what one thread gives; a wall
  // clock beside summed test times would halve YRUN and double YAPP at two threads. Run alone,
  // and measured once more when outside the tolerance: a burst of the shared machine's noise
  // passes the second time, a time-base error fails both.
  workload w;
  w.name = "threads";
  w.queries = 100000;
  w.cpu_base = true;
  const auto t = rayprobe::study::true_costs(w);
  const double tol = rayprobe::study::y_tolerance;
  auto measure = [&] {
    std::vector<rayprobe::minimum_test_output> rows;
    for (unsigned threads : {1u, 2u}) {
      w.threads = threads;
      rows.push_back(rayprobe::study::run(w, "batch:cpu", 5).row);
    }
    return rows;
  };
  auto near = [&](const rayprobe::figure& f, double want) {
    return f.has_value() && std::fabs(f.value() - want) <= tol * std::fabs(want);
  };
  auto within = [&](const std::vector<rayprobe::minimum_test_output>& rows) {
    for (const auto& r : rows)
      if (!near(r.YAPP, t.YAPP()) || !near(r.YRUN, t.YRUN()) || !near(r.YRAT, t.YRAT()))
        return false;
    return near(rows[1].YAPP, rows[0].YAPP.value()) && near(rows[1].YRUN, rows[0].YRUN.value()) &&
           near(rows[1].YRAT, rows[0].YRAT.value());
  };
  std::vector<rayprobe::minimum_test_output> rows = measure();
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  // A sanitizer's build is checked for errors and races, not timed: its costs are not the spins'.
  // Its noise can make one repeat's batch:cpu TMIN_RSA a difference at or below zero, and then
  // the cost model has no T_IT to give: YRAT is undefined for that reason and no other.
  for (const auto& r : rows) {
    CHECK(r.TR.estimator() == "thread-cpu");
    CHECK(r.NRAYS.value() == 100000);
    CHECK(r.YAPP.has_value());
    CHECK(r.YRUN.has_value());
    CAPTURE(r.YRAT.reason());
    CHECK((r.YRAT.has_value() || has(r.YRAT.reason(), "the T_IT cost model needs TMIN_RSA > 0")));
  }
  return;
#endif
  if (!within(rows)) rows = measure();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    CAPTURE(i + 1);  // threads
    const auto& r = rows[i];
    CHECK(r.TR.estimator() == "thread-cpu");
    CHECK(r.NRAYS.value() == 100000);
    CHECK(r.rSI.value() == Approx(static_cast<double>(t.hits) / 100000));
    REQUIRE(r.YAPP.has_value());
    REQUIRE(r.YRUN.has_value());
    REQUIRE(r.YRAT.has_value());
    CHECK(r.YAPP.value() == Approx(t.YAPP()).epsilon(tol));
    CHECK(r.YRUN.value() == Approx(t.YRUN()).epsilon(tol));
    CHECK(r.YRAT.value() == Approx(t.YRAT()).epsilon(tol));
  }
  CHECK(rows[1].YAPP.value() == Approx(rows[0].YAPP.value()).epsilon(tol));
  CHECK(rows[1].YRUN.value() == Approx(rows[0].YRUN.value()).epsilon(tol));
  CHECK(rows[1].YRAT.value() == Approx(rows[0].YRAT.value()).epsilon(tol));
}
