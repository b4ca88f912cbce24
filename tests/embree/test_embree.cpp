// Tests of the Embree adapter's three modes against the naive RSA, its census, its recording and
// replay, and its errors.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <rayprobe/embree/detail/triangulate.hpp>
#include <rayprobe/embree/embree.hpp>
#include <rayprobe/rsa/ideal.hpp>
#include <rayprobe/rsa/naive.hpp>
#include <rayprobe/rsa/registry.hpp>
#include <rayprobe/tp/spd_tracer.hpp>

#include "rsa_check.hpp"

using rayprobe::query_kind;
using rayprobe::scene::vec3;
namespace em = rayprobe::embree;

namespace {

// Every SPD scene at a small size that its generator accepts (as the reference BVH's tests).
const std::pair<const char*, int> spd_scenes[] = {
    {"balls", 2}, {"gears", 1},    {"jacks", 2},  {"lattice", 2}, {"mount", 3},
    {"rings", 2}, {"sombrero", 1}, {"teapot", 3}, {"tetra", 3},   {"tree", 5}};

// The device every test uses: one build thread keeps the tests' timing steady. Embree's task
// scheduler still starts its worker threads when a scene is first committed, so the tests that
// commit one are tagged [threads].
const std::string config = "threads=1";

em::built build(const std::string& spec, const rsa_check::test_case& t) {
  return em::build(spec, t.source, t.prepared, config);
}

}  // namespace

TEST_CASE("triangulate: ear clipping covers a non-convex polygon with its own area") {
  // An L shape (area 3) and a U shape (area 5), both non-convex.
  const std::vector<vec3> l = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
  const std::vector<vec3> comb = {{0, 0, 1}, {3, 0, 1}, {3, 2, 1}, {2, 2, 1},
                                  {2, 1, 1}, {1, 1, 1}, {1, 2, 1}, {0, 2, 1}};
  for (const auto* poly : {&l, &comb}) {
    const auto tris = em::detail::triangulate(*poly);
    CHECK(tris.size() == poly->size() - 2);
    double area = 0;
    for (const auto& t : tris) {
      const vec3 n = glm::cross((*poly)[t[1]] - (*poly)[t[0]], (*poly)[t[2]] - (*poly)[t[0]]);
      CHECK(n.z > 0);  // the polygon's winding is kept
      area += 0.5 * glm::length(n);
    }
    CHECK(area == Approx(0.5 * glm::length(em::detail::newell(*poly))));
  }
}

TEST_CASE("device: an invalid configuration is a rayprobe error") {
  CHECK_THROWS_AS(em::device("threads=abc"), rayprobe::error);
  try {
    em::device d("threads=abc");
  } catch (const rayprobe::error& e) {
    CHECK(e.id() == "rayprobe.embree");
  }
  const auto t = rsa_check::spd_case("balls", 1);
  CHECK_THROWS_AS(em::build("embree", t.source, t.prepared, "threads=abc"), rayprobe::error);
  CHECK_THROWS_AS(build("embree-bvh:leaf=64", t), rayprobe::parse_error);
  CHECK_THROWS_AS(build("embree-fast", t), rayprobe::usage_error);
  CHECK_NOTHROW(em::device(config));
}

TEST_CASE("device: a call Embree rejects reaches the caller as a rayprobe error") {
  const em::device d(config);
  RTCGeometry g = rtcNewGeometry(d.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
  REQUIRE(g);
  d.check("rtcNewGeometry");
  // Triangle vertices must be floats: Embree refuses integers.
  rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_UINT3, 12, 3);
  CHECK_THROWS_WITH(
      d.check("rtcSetNewGeometryBuffer"),
      Catch::StartsWith("[rayprobe.embree] rtcSetNewGeometryBuffer failed: RTC_ERROR_"));
  CHECK_NOTHROW(d.check("nothing"));  // the error was taken
  rtcReleaseGeometry(g);
}

TEST_CASE("native: spheres are hit from inside at the far side", "[threads]") {
  rayprobe::scene::scene s;
  s.objects.push_back({rayprobe::scene::sphere{vec3(1, 2, 3), 2.0}, 0});
  auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
  const em::built b = em::build("embree", s, p, config);
  rayprobe::scene::ray r;
  r.origin = vec3(1, 2, 3);
  r.dir = vec3(0, 0, 1);
  const auto h = b.rsa.timed->closest(r, query_kind::other, {});
  REQUIRE(h.found());
  CHECK(h.hit.t == Approx(2.0).epsilon(1e-6));
  CHECK(h.hit.geometric_normal.z == Approx(1.0));
  CHECK(b.rsa.timed->occluded(r, query_kind::shadow, {}) == 0u);
  r.tmax = 1.5;
  CHECK(b.rsa.timed->occluded(r, query_kind::shadow, {}) == rayprobe::rsa::no_object);
}

TEST_CASE("user geometry (mode 2): agrees exactly with naive on every SPD scene", "[threads]") {
  for (const auto& [name, size] : spd_scenes) {
    const auto t = rsa_check::spd_case(name, size);
    const em::built b = build("embree-user", t);
    const auto rays = rsa_check::test_rays(t, 150, 11);
    rayprobe::counts_since window;
    const auto res = rsa_check::check_against_naive(*t.prepared, b.rsa, rays);
    const rayprobe::counts c = window.elapsed();
    INFO(name << ": " << res.summary());
    CHECK(res.ok());
    CHECK(res.closest.ties == 0);
    // Tests are counted (the counted shooter's half of the queries), steps are not.
    CHECK(c[rayprobe::counter::tests] >= c.hits());
    CHECK(c[rayprobe::counter::successes] >= c.hits());
    CHECK(c[rayprobe::counter::steps] == 0);
    CHECK(b.tests_observable);
    CHECK_FALSE(b.steps_observable);
    CHECK_FALSE(b.census.has_value());
  }
}

TEST_CASE("builder (mode 3): Embree's BVH with our traversal agrees exactly with naive",
          "[threads]") {
  for (const auto& [name, size] : spd_scenes) {
    const auto t = rsa_check::spd_case(name, size);
    const em::builder_bvh bvh(t.prepared, rayprobe::rsa::settings("embree-bvh"), config);
    const auto rays = rsa_check::test_rays(t, 150, 12);
    const auto res = rsa_check::check_against_naive(*t.prepared, bvh, rays);
    INFO(name << ": " << res.summary());
    CHECK(res.ok());
    CHECK(res.closest.ties == 0);
    CHECK(res.steps > 0);
    CHECK(res.elementary_steps > 0);
    CHECK(res.empty_steps == 0);  // a BVH has no empty leaves

    // Census identities of a binary BVH.
    const rayprobe::census c = bvh.census();
    CHECK(c.NE == c.NG + 1);
    CHECK(c.NEE == 0);
    CHECK(c.NER >= t.prepared->size());
    CHECK(c.NER == bvh.refs().size());
    CHECK(c.NG == bvh.pairs().size());
    CHECK(bvh.depth() <= static_cast<int>(em::builder_bvh::max_depth));
    // Every object is referenced.
    std::vector<char> seen(t.prepared->size(), 0);
    for (std::uint32_t id : bvh.refs()) seen.at(id) = 1;
    CHECK(std::count(seen.begin(), seen.end(), 1) == static_cast<long>(seen.size()));

    const em::built b = build("embree-bvh", t);
    REQUIRE(b.census.has_value());
    CHECK(*b.census == c);  // the same scene and settings give the same tree
    CHECK(b.steps_observable);
    CHECK(b.tests_observable);
    const std::vector<rayprobe::scene::ray> some(rays.begin(), rays.begin() + 100);
    const auto res2 = rsa_check::check_against_naive(*t.prepared, b.rsa, some);
    CHECK(res2.ok());
  }
}

TEST_CASE("native (mode 1): agrees with naive but for rare grazing rays", "[threads]") {
  std::size_t queries = 0, differ = 0, ties = 0;
  double worst_t = 0;
  for (const auto& [name, size] : spd_scenes) {
    const auto t = rsa_check::spd_case(name, size);
    const em::built b = build("embree", t);
    CHECK_FALSE(b.tests_observable);
    CHECK_FALSE(b.steps_observable);
    CHECK_FALSE(b.census.has_value());
    const rayprobe::rsa::naive oracle(t.prepared);
    const double scale = std::max(t.prepared->scene_bounds().diagonal(), 1e-300);
    for (const auto& r : rsa_check::test_rays(t, 150, 13)) {
      rayprobe::no_counts nc;
      const auto want = oracle.closest(r, nc);
      const auto got = b.rsa.counted->closest(r, query_kind::other, {});
      CHECK(got.hit.t == b.rsa.timed->closest(r, query_kind::other, {}).hit.t);
      ++queries;
      if (want.id == got.id) {
        // Float rounding grows with the distance and with the coordinates' size.
        const double size =
            std::max({want.hit.t * glm::length(r.dir), glm::length(r.origin), scale});
        if (want.found())
          worst_t = std::max(worst_t, std::abs(want.hit.t - got.hit.t) * glm::length(r.dir) / size);
      } else if (want.found() && got.found() &&
                 std::abs(want.hit.t - got.hit.t) * glm::length(r.dir) <= 1e-5 * scale) {
        ++ties;  // another object at the same distance (a shared edge, a touching pair)
      } else {
        ++differ;
      }
      const std::uint32_t want_any = oracle.occluded(r, nc);
      const std::uint32_t got_any = b.rsa.counted->occluded(r, query_kind::shadow, {});
      ++queries;
      if ((want_any == rayprobe::rsa::no_object) != (got_any == rayprobe::rsa::no_object))
        ++differ;
      else if (got_any != rayprobe::rsa::no_object)
        CHECK(got_any < t.prepared->size());
    }
  }
  WARN("native Embree vs naive: " << differ << " of " << queries << " queries differ ("
                                  << 100.0 * double(differ) / double(queries) << "%), " << ties
                                  << " ties; largest distance error " << worst_t
                                  << " of the larger of distance, origin and scene diagonal");
  CHECK(double(differ) < 1e-3 * double(queries));
  // Float distances: about 1e-7 relative on a head-on hit, more near a tangent (a grazing
  // sphere hit's distance is ill-conditioned), never a different surface.
  CHECK(worst_t < 1e-4);
}

TEST_CASE("native (mode 1): a recording replays in lockstep, returning the recorded hits",
          "[threads]") {
  for (const auto& [name, size] : spd_scenes) {
    const auto t = rsa_check::spd_case(name, size);
    const em::built b = build("embree", t);
    const auto rays = rsa_check::test_rays(t, 200, 14);
    const std::uint32_t units = static_cast<std::uint32_t>((2 * rays.size() + 63) / 64);
    rayprobe::recording rec({std::string(name) + ":" + std::to_string(size), 1, "test",
                             rayprobe::rsa::hit_payload_bytes},
                            units);
    rayprobe::rsa::recording_shooter recorder(b.rsa.timed, rec);
    std::vector<rayprobe::rsa::closest_hit> want;
    std::vector<std::uint32_t> want_any;
    std::uint32_t q = 0;
    for (const auto& r : rays) {
      want.push_back(recorder.closest(r, query_kind::primary, {q / 64, q % 64}));
      ++q;
      want_any.push_back(recorder.occluded(r, query_kind::shadow, {q / 64, q % 64}));
      ++q;
    }
    rayprobe::replayer rp(rec, rayprobe::replay_mode::checking);
    rayprobe::rsa::replay_shooter ideal(t.prepared, rp, {}, true);
    q = 0;
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const auto h = ideal.closest(rays[i], query_kind::primary, {q / 64, q % 64});
      ++q;
      wrong += h.id != want[i].id ||
               (h.found() &&
                (h.hit.t != want[i].hit.t || h.hit.shading_normal != want[i].hit.shading_normal));
      wrong += ideal.occluded(rays[i], query_kind::shadow, {q / 64, q % 64}) != want_any[i];
      ++q;
    }
    INFO(name);
    CHECK(rp.mismatches() == 0);
    CHECK(wrong == 0);
    CHECK_NOTHROW(rp.finish());
  }
}

TEST_CASE("modes 2 and 3: the SPD testing procedure sees the reference BVH's invariants",
          "[threads]") {
  for (const char* name : {"balls", "gears", "tree"}) {
    const auto s = rayprobe::scene::spd::generate(name, 1);
    auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
    rayprobe::tp::spd_settings st;
    st.resolution = 24;
    st.make_image = false;
    const auto ref = rayprobe::tp::trace_spd(s, *rayprobe::rsa::build("bvh", p).timed, st);
    for (const char* mode : {"embree-user", "embree-bvh"}) {
      const em::built b = em::build(mode, s, p, config);
      const auto got = rayprobe::tp::trace_spd(s, *b.rsa.timed, st);
      INFO(name << " " << mode);
      CHECK(got.counts.issued == ref.counts.issued);
      CHECK(got.counts.hits == ref.counts.hits);
    }
  }
}

TEST_CASE("observability: each mode's row says which figures it cannot observe and why",
          "[threads]") {
  const auto t = rsa_check::spd_case("balls", 1);
  const auto rays = rsa_check::test_rays(t, 50, 15);
  for (const char* mode : {"embree", "embree-user", "embree-bvh"}) {
    const em::built b = build(mode, t);
    rayprobe::observations o;
    o.scene = "balls:1";
    o.objects = t.prepared->size();
    b.describe(o);
    rayprobe::counts_since window;
    for (const auto& r : rays) (void)b.rsa.counted->closest(r, query_kind::primary, {});
    o.counted = window.elapsed();
    const rayprobe::minimum_test_output row = rayprobe::compute(o);
    INFO(mode);
    CHECK(o.counted.issued(query_kind::primary) == rays.size());
    const std::string m = mode;
    const auto no = rayprobe::figure_state::not_observable;
    CHECK((row.NG.state() == no) == (m != "embree-bvh"));
    CHECK((row.NTS.state() == no) == (m != "embree-bvh"));
    CHECK((row.NEETS.state() == no) == (m != "embree-bvh"));
    CHECK((row.rITM.state() == no) == (m == "embree"));
    if (m == "embree") {
      CHECK(row.rITM.reason() == em::tests_reason);
      CHECK(row.NG.reason() == em::census_reason);
      CHECK(row.NTS.reason() == em::steps_reason);
    } else {
      CHECK(row.rITM.has_value());
      CHECK(row.rITM.value() >= 1.0);
    }
    if (m == "embree-bvh") {
      CHECK(row.NE.value() == row.NG.value() + 1);
      CHECK(row.NTS.value() >= row.NETS.value());
    }
  }
}
