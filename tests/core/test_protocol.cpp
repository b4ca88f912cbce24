#include <catch2/catch.hpp>
#include <rayprobe/method/protocol.hpp>
#include <rayprobe/probe/hooks.hpp>

#include <string>
#include <vector>

namespace {
// The TP: 100 primary queries, every other one hits, each with 3 steps and 2 tests.
rayprobe::counts fake_tp(bool counted) {
  rayprobe::counts inv;
  for (int i = 0; i < 100; ++i) {
    const bool hit = i % 2 == 0;
    if (counted) {
      RAYPROBE_QUERY_BEGIN(rayprobe::query_kind::primary);
      for (int s = 0; s < 3; ++s) RAYPROBE_STEP_LEAF(1);
      RAYPROBE_TEST(hit);
      RAYPROBE_TEST(false);
      RAYPROBE_QUERY_END(hit);
    }
    inv[rayprobe::issued_counter(rayprobe::query_kind::primary)] += 1;
    inv[rayprobe::hit_counter(rayprobe::query_kind::primary)] += hit;
  }
  return inv;
}
}  // namespace

TEST_CASE("the protocol runs counted, timed and replay runs and computes the row") {
  std::vector<std::string> phases;
  int timed = 0, replays = 0;
  rayprobe::experiment e;
  e.scene = "fake:1";
  e.rsa = "fake";
  e.objects = 10;
  e.census = rayprobe::census{0, 3, 0, 10};
  e.TB = {0.5};
  e.counted_run = [] { return fake_tp(true); };
  e.timed_run = [&] {
    ++timed;
    return rayprobe::timed_times{20.0, 7.75};
  };
  e.replay_run = [&] {
    ++replays;
    return rayprobe::replay_times{5.0, 0.5, fake_tp(false)};
  };
  e.TMIN_estimator = "fake";
  rayprobe::protocol_settings p;
  p.repeats = 3;
  p.warmup = 0;
  p.progress = [&](const char* phase, int, int) { phases.push_back(phase); };
  const auto r = rayprobe::run_experiment(e, p);
  CHECK(timed == 3);
  CHECK(replays == 3);
  CHECK(phases == std::vector<std::string>{"counted", "timed", "replay", "timed", "replay", "timed",
                                           "replay"});
  CHECK(r.NRAYS.value() == 100);
  CHECK(r.rSI.value() == Approx(0.5));
  CHECK(r.rITM.value() == Approx(4.0));  // 200 tests / 50 hits
  CHECK(r.NTS.value() == Approx(3));
  CHECK(r.NE.value() == 3);
  CHECK(r.YRUN.value() == Approx(31));
  CHECK(r.YAPP.value() == Approx(9));
  CHECK(r.YRAT.value() == Approx(0.5));
  CHECK(r.TR.spread_of().repeats == 3);
  CHECK(r.YRUN.estimator() == "fake");
}

TEST_CASE("the protocol refuses a replay whose queries differ from the counted run") {
  rayprobe::experiment e;
  e.counted_run = [] { return fake_tp(true); };
  e.timed_run = [] { return rayprobe::timed_times{1.0}; };
  e.replay_run = [] {
    auto inv = fake_tp(false);
    inv[rayprobe::hit_counter(rayprobe::query_kind::primary)] -= 1;
    return rayprobe::replay_times{1.0, 0.1, inv};
  };
  CHECK_THROWS_AS(rayprobe::run_experiment(e), rayprobe::divergence_error);
  e.counted_run = [] { return fake_tp(false); };  // the RSA counted nothing: TP and RSA disagree
  CHECK_THROWS_WITH(rayprobe::run_experiment(e), Catch::Contains("differ from the TP's"));
  rayprobe::experiment empty;
  CHECK_THROWS_AS(rayprobe::run_experiment(empty), rayprobe::usage_error);
}

TEST_CASE("a cost model that cannot cost a repeat leaves YRAT undefined and says why") {
  rayprobe::experiment e;
  e.counted_run = [] { return fake_tp(true); };
  e.timed_run = [] { return rayprobe::timed_times{20.0}; };
  int i = 0;
  // The second repeat's TMIN_RSA is a noise-level difference below zero.
  e.replay_run = [&] {
    return rayprobe::replay_times{5.0, ++i == 2 ? -0.25 : 0.5, fake_tp(false)};
  };
  e.t_it_model = [](const rayprobe::counts&, double tmin) { return tmin > 0 ? 4 * tmin : -1.0; };
  rayprobe::protocol_settings p;
  p.repeats = 3;
  p.warmup = 0;  // the replays counted by i are the repeats
  const auto r = rayprobe::run_experiment(e, p);
  CHECK_FALSE(r.YRAT.has_value());
  CHECK(r.YRAT.reason() ==
        "the T_IT cost model needs TMIN_RSA > 0; repeat 2 measured -250.0000 ms");
  CHECK(r.YRUN.has_value());  // the median TMIN_RSA is positive
  i = 0;
  e.t_it_model = [](const rayprobe::counts&, double tmin) { return 4 * tmin; };
  e.replay_run = [&] { return rayprobe::replay_times{5.0, 0.5, fake_tp(false)}; };
  const auto ok = rayprobe::run_experiment(e, p);
  CHECK(ok.YRAT.value() == Approx(2.0 / 15.5));  // T_IT 2 s of TR - TAPP = 20 - 4.5
  rayprobe::experiment none = e;
  none.t_it_model = nullptr;
  CHECK(rayprobe::run_experiment(none, p).YRAT.reason() == "T_IT not measured");
}

TEST_CASE("the protocol's warm-up runs come before the repeats and are discarded") {
  // The first timed run and replay pay one-off costs (here 100 s more): a warm-up takes them.
  int timed = 0, replays = 0;
  rayprobe::experiment e;
  e.scene = "fake:1";
  e.rsa = "fake";
  e.counted_run = [] { return fake_tp(true); };
  e.timed_run = [&] { return rayprobe::timed_times{timed++ == 0 ? 120.0 : 20.0, -1}; };
  e.replay_run = [&] {
    return rayprobe::replay_times{replays++ == 0 ? 105.0 : 5.0, 0.5, fake_tp(false)};
  };
  std::vector<std::string> phases;
  rayprobe::protocol_settings p;
  p.repeats = 2;
  p.progress = [&](const char* phase, int, int) { phases.push_back(phase); };
  CHECK(p.warmup == 1);  // the default
  const auto r = rayprobe::run_experiment(e, p);
  CHECK(phases ==
        std::vector<std::string>{"counted", "warm-up", "timed", "replay", "timed", "replay"});
  CHECK(timed == 3);
  CHECK(r.TR.samples() == std::vector<double>{20.0, 20.0});
  CHECK(r.TAPP.samples() == std::vector<double>{4.5, 4.5});
  timed = replays = 0;
  p.warmup = 0;
  CHECK(rayprobe::run_experiment(e, p).TR.samples() == std::vector<double>{120.0, 20.0});
  p.warmup = -1;
  CHECK_THROWS_AS(rayprobe::run_experiment(e, p), rayprobe::usage_error);
  // a warm-up replay is checked like every other
  p.warmup = 1;
  e.replay_run = [] { return rayprobe::replay_times{5.0, 0.5, fake_tp(false) + fake_tp(false)}; };
  CHECK_THROWS_WITH(rayprobe::run_experiment(e, p), Catch::Contains("warm-up replay 1 issued"));
}
