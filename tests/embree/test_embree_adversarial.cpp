// Adversarial rays (tp/adversarial.hpp) against the three Embree modes: invalid queries are
// answered "no hit" by every mode; the modes over our exact tests agree with naive on every other
// query, including negative tmin, tiny directions and far origins (the adapter moves such rays
// into the scene's box before Embree gets them); native Embree's float answers agree or tie.

#include <catch2/catch.hpp>

#include <cmath>
#include <iterator>
#include <memory>
#include <string>

#include <rayprobe/rsa/registry.hpp>

#include <rayprobe/embree/embree.hpp>
#include <rayprobe/tp/adversarial.hpp>

#include "rsa_check.hpp"

namespace {

namespace tp = rayprobe::tp;
using C = tp::adversarial_class;

const tp::adversarial_tally& of(const tp::adversarial_rsa_result& r, C c) {
  return r.by_class[static_cast<std::size_t>(c)];
}

}  // namespace

TEST_CASE("Embree modes under adversarial rays", "[threads]") {
  for (const char* scene : {"tetra", "balls"}) {
    const auto tc = rsa_check::spd_case(scene, 1);
    const tp::adversarial_generator g(tc.source, *tc.prepared, 1);
    tp::adversarial_settings st;
    st.count = 60 * g.classes().size();
    for (const std::string& mode : rayprobe::embree::modes()) {
      const auto b = rayprobe::embree::build(mode, tc.source, tc.prepared, "threads=1");
      const double tol = mode == "embree" ? 1e-4 : 1e-9;
      const auto rep = tp::check_adversarial(*tc.prepared, g, {{b.rsa.name, b.rsa.timed, tol, {}}},
                                             st, std::string(scene) + ":1");
      const auto& r = rep.rsas[0];
      std::string examples;
      for (const auto& e : r.examples) examples += "\n" + e.text;
      INFO(scene << " " << r.name << examples);
      const auto& t = r.total;
      CHECK(t.agreements + t.ties + t.invalid + t.disagreements == st.count);
      // Every invalid query is answered "no hit", and no other query is invalid.
      CHECK(of(r, C::invalid).invalid == 60);
      CHECK(t.invalid == 60);
      CHECK(t.refused == 0);
      CHECK(t.rejected == 0);
      // No disagreement in any mode: native Embree's float answers are ties within its
      // tolerance (grazes of vertices and edges, faces whose plane holds the ray).
      CHECK(t.disagreements == 0);
      if (mode == "embree") {
        CHECK(t.ties > 0);  // float answers do differ from naive's on these rays
      } else {
        // Our exact tests under Embree's traversal or over Embree's BVH: in the tiny, long and
        // huge classes too.
        CHECK(of(r, C::tiny).agreements + of(r, C::tiny).ties == 60);
        CHECK(of(r, C::huge).agreements + of(r, C::huge).ties == 60);
        CHECK(of(r, C::long_interval).agreements + of(r, C::long_interval).ties == 60);
      }
    }
  }
}

TEST_CASE(
    "embree: far origins, huge and tiny directions and a negative tmin are answered as naive does",
    "[threads]") {
  const auto t = rsa_check::spd_case("balls", 1);
  const auto naive = rayprobe::rsa::build("naive", t.prepared, &t.source);
  using rayprobe::scene::ray;
  const double inf = rayprobe::scene::infinity;
  const ray rays[] = {
      ray{{2e18, 0, 0}, {-1, 0, 0}, 0, inf},       // beyond Embree's float range
      ray{{1e300, 0.01, 0}, {-1, 0, 0}, 0, inf},   // beyond any float
      ray{{0, 0, 0}, {0, -3e18, 1}, 0, inf},       // a huge direction
      ray{{0.01, 0, 3}, {0, 0, -1e-300}, 0, inf},  // a tiny one (0 in float)
      ray{{0.01, 0, 3}, {0, 0, 1}, -1e9, 0},       // the hits lie behind the origin
      ray{{0.01, 0, 3}, {0, 0, 1}, -inf, inf},     // the whole line
      ray{{0.01, 0.02, 3}, {0, 0, 1}, 0, inf},     // an ordinary ray that misses
  };
  for (const char* mode : {"embree", "embree-user", "embree-bvh"}) {
    const auto b = rayprobe::embree::build(mode, t.source, t.prepared, "threads=1");
    for (std::size_t i = 0; i < std::size(rays); ++i) {
      INFO(mode << ", ray " << i);
      const auto want = naive.timed->closest(rays[i], rayprobe::query_kind::other, {});
      const auto got = b.rsa.timed->closest(rays[i], rayprobe::query_kind::other, {});
      const bool native = std::string(mode) == "embree";
      CHECK(got.found() == want.found());
      if (want.found() && got.found()) {
        CHECK(got.hit.t == Approx(want.hit.t).epsilon(native ? 1e-4 : 1e-12));
        // Native Embree ranks hits by its float distances from the moved origin; from 1e300 away
        // naive's double distances are all equal and the lower id wins: a tie.
        if (!native || i != 1) CHECK(got.id == want.id);
      }
      const bool occluded = b.rsa.timed->occluded(rays[i], rayprobe::query_kind::shadow, {}) !=
                            rayprobe::rsa::no_object;
      CHECK(occluded == want.found());
    }
    CHECK(naive.timed->closest(rays[4], rayprobe::query_kind::other, {}).found());
    CHECK(naive.timed->closest(rays[0], rayprobe::query_kind::other, {}).found());
  }
}

TEST_CASE("embree: a scene beyond Embree's float range is refused with an error, not an abort",
          "[threads]") {
  rayprobe::scene::scene s;
  s.materials.push_back({});
  s.objects.push_back({rayprobe::scene::sphere{{3e18, 0, 0}, 1}, 0});
  const auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
  for (const char* mode : {"embree", "embree-user"}) {
    const auto b = rayprobe::embree::build(mode, s, p, "threads=1");
    INFO(mode);
    rayprobe::scene::ray r;
    r.origin = {3e18, 0, 10};
    r.dir = {0, 0, -1};
    CHECK_THROWS_WITH(b.rsa.timed->closest(r, rayprobe::query_kind::primary, {}),
                      Catch::Contains("beyond 1.8e18") && Catch::Contains("rayprobe.embree"));
    CHECK_THROWS_AS(b.rsa.counted->occluded(r, rayprobe::query_kind::shadow, {}),
                    rayprobe::usage_error);
  }
}
