#include <catch2/catch.hpp>
#include <rayprobe/rsa/capture.hpp>
#include <rayprobe/rsa/ideal.hpp>
#include <rayprobe/rsa/registry.hpp>
#include <rayprobe/tp/spd_tracer.hpp>

#include "rsa_check.hpp"

using rayprobe::query_key;
using rayprobe::query_kind;

namespace {
struct run_result {
  std::vector<rayprobe::rsa::closest_hit> closest;
  std::vector<std::uint32_t> occ;
};
// A sequential TP: unit = query / 64, index = query % 64; each ray asked closest, then any-hit.
run_result run(const rayprobe::rsa::shooter& s, const std::vector<rayprobe::scene::ray>& rays) {
  run_result r;
  std::uint32_t q = 0;
  for (const auto& ray : rays) {
    r.closest.push_back(s.closest(ray, query_kind::primary, {q / 64, q % 64}));
    ++q;
    auto shadow = ray;
    shadow.tmax = std::min(ray.tmax, 5.0);
    r.occ.push_back(s.occluded(shadow, query_kind::shadow, {q / 64, q % 64}));
    ++q;
  }
  return r;
}
std::uint32_t units_for(std::size_t rays) {
  return static_cast<std::uint32_t>((2 * rays + 63) / 64);
}
}  // namespace

TEST_CASE("ideal RSA: a BVH recording replays in lockstep with one test per hit") {
  const auto t = rsa_check::spd_case("balls", 1);
  const auto rays = rsa_check::test_rays(t, 300, 5);
  const auto bvh = rayprobe::rsa::build("bvh", t.prepared);
  rayprobe::recording rec({"balls:1", 1, "test", 0}, units_for(rays.size()));
  auto recorder = std::make_shared<rayprobe::rsa::recording_shooter>(bvh.timed, rec);
  const run_result want = run(*recorder, rays);
  CHECK(rec.queries() == 2 * rays.size());

  for (const char* est : {"none", "per-call", "sampled:4", "batch"}) {
    rayprobe::replayer rp(rec);
    rayprobe::rsa::replay_shooter ideal(t.prepared, rp, rayprobe::rsa::replay_timing::parse(est),
                                        false, rec.units());
    ideal.reset();
    rayprobe::counts_since window;
    const run_result got = run(ideal, rays);
    REQUIRE_NOTHROW(rp.finish());
    std::size_t hits = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      CHECK(got.closest[i].id == want.closest[i].id);
      if (want.closest[i].found()) {
        ++hits;
        CHECK(got.closest[i].hit.t == want.closest[i].hit.t);
      }
      CHECK(got.occ[i] == want.occ[i]);
    }
    CHECK(hits > 20);
    const double tmin = ideal.tmin_seconds();
    if (std::string(est) == "none")
      CHECK(tmin == 0);
    else
      CHECK(tmin > 0);
    // the replay touched no acceleration structure: no steps were counted
    CHECK(window.elapsed()[rayprobe::counter::steps] == 0);
  }
}

TEST_CASE("ideal RSA: replay refuses other rays and a recording of another scene") {
  const auto t = rsa_check::spd_case("tetra", 1);
  const auto rays = rsa_check::test_rays(t, 100, 9);
  const auto bvh = rayprobe::rsa::build("bvh", t.prepared);
  rayprobe::recording rec({"tetra:1", 1, "test", 0}, units_for(rays.size()));
  rayprobe::rsa::recording_shooter recorder(bvh.timed, rec);
  (void)run(recorder, rays);
  {
    rayprobe::replayer rp(rec);
    rayprobe::rsa::replay_shooter ideal(t.prepared, rp);
    auto other = rays;
    other[7].dir.x += 1e-3;  // one ray changed
    CHECK_THROWS_AS(run(ideal, other), rayprobe::divergence_error);
  }
  {
    // the same rays against a scene where a recorded object is gone: the replayed test fails
    auto moved = t.source;
    for (auto& o : moved.objects)
      if (auto* p = std::get_if<rayprobe::scene::polygon>(&o.geometry))
        for (auto& v : p->vertices) v += rayprobe::scene::vec3(100, 0, 0);
    auto prepared = std::make_shared<const rayprobe::scene::prepared_scene>(moved);
    rayprobe::replayer rp(rec);
    rayprobe::rsa::replay_shooter ideal(prepared, rp);
    CHECK_THROWS_WITH(run(ideal, rays), Catch::Contains("is not met by the replayed ray"));
  }
}

TEST_CASE("ideal RSA: recorded hits returned with the test still paid") {
  const auto t = rsa_check::spd_case("balls", 1);
  const auto rays = rsa_check::test_rays(t, 100, 3);
  const auto bvh = rayprobe::rsa::build("bvh", t.prepared);
  rayprobe::recording rec({"balls:1", 1, "test", rayprobe::rsa::hit_payload_bytes},
                          units_for(rays.size()));
  rayprobe::rsa::recording_shooter recorder(bvh.timed, rec);
  const run_result want = run(recorder, rays);
  rayprobe::replayer rp(rec);
  rayprobe::rsa::replay_shooter ideal(t.prepared, rp,
                                      rayprobe::rsa::replay_timing::parse("per-call"), true);
  ideal.reset();
  const run_result got = run(ideal, rays);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    CHECK(got.closest[i].id == want.closest[i].id);
    if (want.closest[i].found()) {
      CHECK(got.closest[i].hit.t == want.closest[i].hit.t);
      CHECK(got.closest[i].hit.shading_normal == want.closest[i].hit.shading_normal);
    }
  }
  CHECK(ideal.tmin_seconds() > 0);
  CHECK_THROWS_AS(rayprobe::rsa::replay_timing::parse("sampled:0"), rayprobe::usage_error);
  CHECK_THROWS_AS(rayprobe::rsa::replay_timing::parse("fast"), rayprobe::usage_error);
}

TEST_CASE(
    "ideal RSA: every reference RSA records the same closest-hit answers, and with the nearest "
    "occluder the same any-hit answers") {
  // TMIN_RSA is the same for every RSA only where the recordings are: closest-hit answers are
  // (no ties at equal distance on these scenes); any-hit answers name whichever occluder the RSA
  // met first unless the recorder asks for the nearest object on the shadow ray
  // (examples/benchmarks/replay_answers measures what the difference does to TMIN_RSA).
  std::size_t any_differ = 0;
  for (const char* scene : {"gears", "balls", "mount", "rings"}) {
    const auto t = rsa_check::spd_case(scene, 1);
    rayprobe::tp::spd_settings st;
    st.resolution = 32;
    st.make_image = false;
    const std::uint32_t units = rayprobe::tp::spd_units(t.source, st);
    std::vector<std::vector<std::int32_t>> found, nearest;
    std::vector<rayprobe::rsa::captured_query> first;
    for (const char* spec : {"grid", "kdtree", "bvh"}) {
      const auto b = rayprobe::rsa::build(spec, t.prepared, &t.source);
      for (const bool near : {false, true}) {
        rayprobe::recording rec({scene, 0, "test", 0}, units);
        auto recorder = std::make_shared<rayprobe::rsa::recording_shooter>(
            b.timed, rec, near ? b.timed : nullptr);
        std::vector<rayprobe::rsa::captured_query> qs;
        const rayprobe::rsa::capturing_shooter cap(*recorder, qs);
        (void)rayprobe::tp::trace_spd(t.source, cap, st);
        CHECK(recorder->unconfirmed_occluders() == 0);
        if (first.empty()) first = qs;
        (near ? nearest : found).push_back(rayprobe::rsa::recorded_ids(rec, qs));
      }
    }
    std::size_t closest = 0, occluded = 0;
    for (std::size_t k = 1; k < found.size(); ++k) {
      REQUIRE(found[k].size() == found[0].size());
      REQUIRE(nearest[k].size() == found[0].size());
      for (std::size_t i = 0; i < found[0].size(); ++i) {
        INFO(scene << " query " << i << (first[i].any ? " (any-hit)" : " (closest)"));
        CHECK(nearest[k][i] == nearest[0][i]);
        CHECK((found[k][i] < 0) == (nearest[k][i] < 0));
        if (first[i].any) {
          any_differ += found[k][i] != found[0][i];
          occluded += k == 1 && found[0][i] >= 0;
        } else {
          CHECK(found[k][i] == found[0][i]);
          CHECK(nearest[k][i] == found[k][i]);
          closest += k == 1;
        }
      }
    }
    CHECK(closest > 1000);
    CHECK(occluded > 100);
  }
  CHECK(any_differ > 0);  // without the nearest occluder, the RSAs' recordings do differ
}
