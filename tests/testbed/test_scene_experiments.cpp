// The experiments of several RSAs on one scene, checked together (tp/scene_experiments.hpp).

#include <catch2/catch.hpp>

#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <rayprobe/rsa/naive.hpp>
#include <rayprobe/rsa/registry.hpp>
#include <rayprobe/scene/spd/spd.hpp>
#include <rayprobe/tp/scene_experiments.hpp>

namespace {

namespace tp = rayprobe::tp;

tp::scene_settings small_settings() {
  tp::scene_settings st;
  st.experiment.tp.resolution = 16;
  st.experiment.repeats = 2;
  return st;
}

bool has_note(const rayprobe::minimum_test_output& row, const std::string& what) {
  for (const auto& n : row.notes)
    if (n.find(what) != std::string::npos) return true;
  return false;
}

// An RSA that finds nothing: wrong on every scene with something in view.
struct blind_rsa {
  template <class Counts>
  rayprobe::rsa::closest_hit closest(const rayprobe::scene::ray&, Counts&) const {
    return {};
  }
  template <class Counts>
  std::uint32_t occluded(const rayprobe::scene::ray&, Counts&) const {
    return rayprobe::rsa::no_object;
  }
  std::string name() const { return "blind"; }
  rayprobe::census census() const { return {}; }
};

tp::rsa_under_test blind(bool exact) {
  tp::rsa_under_test u;
  u.built = rayprobe::rsa::make_built(std::make_shared<const blind_rsa>(), 0.0);
  u.exact_tests = exact;
  return u;
}

}  // namespace

TEST_CASE("RSAs taking turns on one scene: one ideal RSA, pooled, the scene's invariants",
          "[threads]") {
  const auto s = rayprobe::scene::spd::generate("tetra", 1);
  const auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
  auto st = small_settings();
  std::mutex m;
  std::set<std::size_t> told;
  st.progress = [&](std::size_t j, const char*, int, int) {
    std::lock_guard<std::mutex> lock(m);
    told.insert(j);
  };
  const auto r = tp::run_scene_experiments(s, p, {"bvh", "kdtree"}, st);
  REQUIRE(r.rsas.size() == 2);
  CHECK(told == std::set<std::size_t>{0, 1});
  CHECK(r.scene == s.name);
  CHECK(r.rsas[0].spec == "bvh");
  CHECK(r.rsas[1].spec == "kdtree");
  CHECK(r.recordings == rayprobe::replays_known::same);  // the nearest occluder: the same answers
  REQUIRE(r.invariants);
  CHECK(*r.invariants == r.rsas[0].result.counted.counts);
  CHECK(r.notes.empty());
  for (const auto& x : r.rsas) {
    CHECK(x.exact_tests);
    CHECK(x.seconds > 0);
    CHECK(has_note(x.result.row, "pooled over the identical replays of 2 RSAs"));
  }
  // Pooled: one TMIN_RSA and TAPP for the scene.
  CHECK(r.rsas[0].result.row.TMIN_RSA.value() == r.rsas[1].result.row.TMIN_RSA.value());
  CHECK(r.rsas[0].result.row.TAPP.value() == r.rsas[1].result.row.TAPP.value());
}

TEST_CASE("RSAs one after another with their own replays are not pooled") {
  const auto s = rayprobe::scene::spd::generate("tetra", 1);
  const auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
  auto st = small_settings();
  st.order = tp::run_order::sequence;
  st.ideal = tp::ideal_mode::own;
  const auto r = tp::run_scene_experiments(s, p, {"bvh", "naive"}, st);
  REQUIRE(r.rsas.size() == 2);
  CHECK(r.recordings == rayprobe::replays_known::same);
  for (const auto& x : r.rsas) CHECK_FALSE(has_note(x.result.row, "pooled"));
  // One RSA alone: nothing to compare its recording with.
  CHECK(tp::run_scene_experiments(s, p, {"bvh"}, st).recordings ==
        rayprobe::replays_known::unknown);
}

TEST_CASE("an exact RSA with other invariants is an error, an inexact one's row says so") {
  const auto s = rayprobe::scene::spd::generate("tetra", 1);
  const auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
  auto st = small_settings();
  st.order = tp::run_order::sequence;
  st.experiment.repeats = 1;
  auto build = [&](bool exact) {
    return [&, exact](const std::string& spec) {
      if (spec == "blind") return blind(exact);
      tp::rsa_under_test u;
      u.built = rayprobe::rsa::build(spec, p, &s);
      return u;
    };
  };
  CHECK_THROWS_WITH(tp::run_scene_experiments(s, p, {"bvh", "blind"}, build(true), st),
                    Catch::Contains("one of the RSAs is wrong"));
  // Met before the exact RSA, the inexact one waits for its invariants.
  const auto r = tp::run_scene_experiments(s, p, {"blind", "bvh"}, build(false), st);
  REQUIRE(r.invariants);
  CHECK(*r.invariants == r.rsas[1].result.counted.counts);
  CHECK_FALSE(r.rsas[0].exact_tests);
  CHECK(has_note(r.rsas[0].result.row, "invariants differ from the exact RSAs'"));
  CHECK_FALSE(has_note(r.rsas[1].result.row, "invariants differ"));
  REQUIRE(r.notes.size() == 1);
  CHECK(r.notes[0].rfind("blind: invariants differ", 0) == 0);
  CHECK(r.recordings == rayprobe::replays_known::differ);
  for (const auto& x : r.rsas)
    CHECK(has_note(x.result.row, "the RSAs' recordings differ on this scene"));
}

TEST_CASE("each RSA's recording goes to the file the settings name", "[threads]") {
  const auto s = rayprobe::scene::spd::generate("tetra", 1);
  const auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
  auto st = small_settings();
  st.experiment.repeats = 1;
  st.recording_file = [](const std::string& spec) {
    return std::string(RAYPROBE_TEST_OUT) + "/scene_experiments_" + spec + ".rprec";
  };
  const auto r = tp::run_scene_experiments(s, p, {"bvh", "grid"}, st);
  for (const auto& x : r.rsas) {
    CHECK(x.recording_file ==
          std::string(RAYPROBE_TEST_OUT) + "/scene_experiments_" + x.spec + ".rprec");
    CHECK(x.result.recording_bytes > 0);
  }
}
