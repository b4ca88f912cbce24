// The SPD tracer's spawning rules on toy scenes whose ray counts are known by hand: mirrors,
// glass, total internal reflection, the shadow-ray rule and the two-sided rule.

#include <catch2/catch.hpp>

#include <cmath>

#include <rayprobe/tp/spd_tracer.hpp>

#include "test_tp_helpers.hpp"

using namespace rayprobe;
using rayprobe::scene::vec3;
using tp_check::square_z;

namespace {

constexpr int res = 8;  // 9 x 9 = 81 corner rays
constexpr std::uint64_t corners = 81;

scene::material mat(double ks, double t, double ior = 1.5) {
  scene::material m;
  m.kd = 0.5;
  m.ks = ks;
  m.shine = 10;
  m.t = t;
  m.ior = ior;
  return m;
}

scene::scene base(const vec3& from, const vec3& at, const vec3& up, double angle) {
  scene::scene s;
  s.name = "toy";
  s.camera.from = from;
  s.camera.at = at;
  s.camera.up = up;
  s.camera.angle = angle;
  return s;
}

tp::ray_counts run(const scene::scene& s, int depth = 5, bool patches_two_sided = true) {
  const rsa::built_rsa b = tp_check::build(s, "naive");
  tp::spd_settings st;
  st.resolution = res;
  st.max_depth = depth;
  st.two_sided_patches = patches_two_sided;
  return tp::trace_spd(s, *b.counted, st).counts;
}

std::uint64_t issued(const tp::ray_counts& c, query_kind k) { return c.issued_of(k); }
std::uint64_t hits(const tp::ray_counts& c, query_kind k) { return c.hits_of(k); }

}  // namespace

TEST_CASE("tp rules: a mirror facing the eye spawns one reflected ray per corner", "[tp][rules]") {
  scene::scene s = base(vec3(0, 0, 5), vec3(0, 0, 0), vec3(0, 1, 0), 20);
  scene::builder b(s);
  b.set_material(mat(0.8, 0));
  b.add(square_z(0, 100, true));
  const tp::ray_counts c = run(s);
  CHECK(issued(c, query_kind::primary) == corners);
  CHECK(hits(c, query_kind::primary) == corners);
  CHECK(issued(c, query_kind::reflected) == corners);  // back to the eye, into the void
  CHECK(hits(c, query_kind::reflected) == 0);
  CHECK(issued(c, query_kind::refracted) == 0);
  CHECK(issued(c, query_kind::shadow) == 0);  // no lights
  CHECK(c.tir == 0);
}

TEST_CASE("tp rules: between two parallel mirrors the tree stops at depth 5", "[tp][rules]") {
  scene::scene s = base(vec3(0, 0, 0), vec3(0, 0, -1), vec3(0, 1, 0), 20);
  scene::builder b(s);
  b.set_material(mat(0.8, 0));
  b.add(square_z(-1, 1000, true));  // in front, facing the eye
  b.add(square_z(1, 1000, false));  // behind the eye, facing it
  for (int depth : {1, 2, 5, 7}) {
    const tp::ray_counts c = run(s, depth);
    CAPTURE(depth);
    CHECK(hits(c, query_kind::primary) == corners);
    CHECK(issued(c, query_kind::reflected) == corners * (depth - 1));
    CHECK(hits(c, query_kind::reflected) == corners * (depth - 1));
  }
}

TEST_CASE("tp rules: a glass sphere: reflect and refract at every hit, no TIR inside",
          "[tp][rules]") {
  // The sphere fills the view; every primary ray enters it. Per corner: reflected at depths
  // 2 (outside, misses), 3, 4, 5 (inside, hit); refracted at depth 2 (inside, hits) and 3, 4, 5
  // (out, miss).
  scene::scene s = base(vec3(0, 0, 3), vec3(0, 0, 0), vec3(0, 1, 0), 10);
  scene::builder b(s);
  b.set_material(mat(0, 0.9));  // Ks = 0: a transmitter still reflects
  b.add(scene::sphere{vec3(0, 0, 0), 1.0});
  const tp::ray_counts c = run(s);
  CHECK(hits(c, query_kind::primary) == corners);
  CHECK(issued(c, query_kind::reflected) == 4 * corners);
  CHECK(hits(c, query_kind::reflected) == 3 * corners);
  CHECK(issued(c, query_kind::refracted) == 4 * corners);
  CHECK(hits(c, query_kind::refracted) == corners);
  CHECK(c.tir == 0);
}

TEST_CASE("tp rules: total internal reflection leaving glass, none entering", "[tp][rules]") {
  // A transmitting polygon in the plane y = 0 with outward normal +y, looked at 70° off its
  // normal (critical angle for ior 1.5: 41.8°).
  const double a = 70.0 * 3.14159265358979323846 / 180.0;
  scene::polygon p;
  p.vertices = {vec3(-100, 0, -100), vec3(-100, 0, 100), vec3(100, 0, 100), vec3(100, 0, -100)};
  SECTION("from below: leaving the glass, every refraction is a TIR") {
    const vec3 from(0, -1, 0);
    scene::scene s = base(from, from + vec3(std::sin(a), std::cos(a), 0), vec3(0, 0, 1), 2);
    scene::builder b(s);
    b.set_material(mat(0.1, 0.9));
    b.add(p);
    const tp::ray_counts c = run(s);
    CHECK(hits(c, query_kind::primary) == corners);
    CHECK(issued(c, query_kind::reflected) == corners);
    CHECK(hits(c, query_kind::reflected) == 0);
    CHECK(issued(c, query_kind::refracted) == 0);
    CHECK(c.tir == corners);
  }
  SECTION("from above: entering, refracted rays go on down") {
    const vec3 from(0, 1, 0);
    scene::scene s = base(from, from + vec3(std::sin(a), -std::cos(a), 0), vec3(0, 0, 1), 2);
    scene::builder b(s);
    b.set_material(mat(0.1, 0.9));
    b.add(p);
    const tp::ray_counts c = run(s);
    CHECK(issued(c, query_kind::reflected) == corners);
    CHECK(issued(c, query_kind::refracted) == corners);
    CHECK(hits(c, query_kind::refracted) == 0);
    CHECK(c.tir == 0);
  }
}

TEST_CASE("tp rules: shadow rays only toward lights the (turned) normal faces", "[tp][rules]") {
  // The eye at z = 5 looks at a polygon in z = 0; one light on the eye's side or behind.
  struct row {
    bool normal_to_eye;
    double t;
    bool patch;
    bool two_sided_patches;
    double light_z;
    bool shadow_expected;
  };
  const row rows[] = {
      {true, 0, false, true, 10, true},     // opaque, facing eye and light
      {true, 0, false, true, -10, false},   // light behind the surface
      {false, 0, false, true, 10, false},   // one-sided seen from behind: outward normal away
      {false, 0, false, true, -10, true},   // ... which faces the light behind
      {false, 0.5, false, true, 10, true},  // transmitter: normal turned toward the eye
      {false, 0.5, false, true, -10, false},
      {true, 0.5, false, true, -10, false},  // also on transmitting surfaces
      {false, 0, true, true, 10, true},      // patch, two-sided (the teapot rule)
      {false, 0, true, false, 10, false},    // patch, one-sided when the rule is off
  };
  for (const row& r : rows) {
    scene::scene s = base(vec3(0, 0, 5), vec3(0, 0, 0), vec3(0, 1, 0), 20);
    scene::builder b(s);
    b.add_light(scene::light{vec3(0.3, 0.2, r.light_z)});
    b.set_material(mat(0, r.t));
    const scene::polygon q = square_z(0, 100, r.normal_to_eye);
    if (r.patch) {
      scene::patch pp;
      pp.vertices = {q.vertices[0], q.vertices[1], q.vertices[2]};
      const vec3 n(0, 0, r.normal_to_eye ? 1 : -1);
      pp.normals = {n, n, n};
      b.add(pp);
      // Cover the other half of the view with the other triangle.
      scene::patch pq;
      pq.vertices = {q.vertices[0], q.vertices[2], q.vertices[3]};
      pq.normals = {n, n, n};
      b.add(pq);
    } else {
      b.add(q);
    }
    const tp::ray_counts c = run(s, 1, r.two_sided_patches);
    CAPTURE(r.normal_to_eye, r.t, r.patch, r.two_sided_patches, r.light_z);
    CHECK(hits(c, query_kind::primary) == corners);
    CHECK(issued(c, query_kind::shadow) == (r.shadow_expected ? corners : 0));
    CHECK(hits(c, query_kind::shadow) == 0);  // nothing else in the scene
  }
}

TEST_CASE("tp rules: every object blocks shadow rays, up to the light only", "[tp][rules]") {
  // A floor facing the eye and a light; a transmitting blocker between floor and light hides
  // the light from every corner ray's hit point; a sphere beyond the light blocks nothing.
  scene::scene s = base(vec3(0, 0, 5), vec3(0, 0, 0), vec3(0, 1, 0), 10);
  scene::builder b(s);
  b.add_light(scene::light{vec3(0, 0, 20)});
  b.set_material(mat(0, 0));
  b.add(square_z(0, 100, true));
  b.add(scene::sphere{vec3(0, 0, 40), 5.0});  // beyond the light
  SECTION("without a blocker") {
    const tp::ray_counts c = run(s, 1);
    CHECK(issued(c, query_kind::shadow) == corners);
    CHECK(hits(c, query_kind::shadow) == 0);
  }
  SECTION("with a glass plate at z = 10 (not seen: the eye is below it)") {
    b.set_material(mat(0, 0.9));
    b.add(square_z(10, 100, true));
    const tp::ray_counts c = run(s, 1);
    CHECK(issued(c, query_kind::shadow) == corners);
    CHECK(hits(c, query_kind::shadow) == corners);
  }
}

TEST_CASE("tp rules: bad settings are refused", "[tp][rules]") {
  scene::scene s = base(vec3(0, 0, 5), vec3(0, 0, 0), vec3(0, 1, 0), 20);
  scene::builder b(s);
  b.add(square_z(0, 1, true));
  const rsa::built_rsa r = tp_check::build(s, "naive");
  tp::spd_settings st;
  st.resolution = 4;
  st.max_depth = 0;
  CHECK_THROWS_AS(tp::trace_spd(s, *r.counted, st), rayprobe::usage_error);
  st.max_depth = 5;
  st.tile = 0;
  CHECK_THROWS_AS(tp::trace_spd(s, *r.counted, st), rayprobe::usage_error);
  st.tile = 16;
  st.offset = -1;
  CHECK_THROWS_AS(tp::trace_spd(s, *r.counted, st), rayprobe::usage_error);
  st.offset = 1e-6;
  st.resolution = 0;
  s.camera.height = 256;  // not square, and no resolution given
  CHECK_THROWS_WITH(tp::trace_spd(s, *r.counted, st), Catch::Contains("not square"));
  s.camera.height = 512;
  st.resolution = 4;
  scene::scene bad = s;
  bad.materials[0].t = 0.5;
  bad.materials[0].ior = 0;
  CHECK_THROWS_WITH(tp::trace_spd(bad, *r.counted, st), Catch::Contains("index of refraction"));
  bad = s;
  bad.lights.push_back(scene::light{vec3(std::nan(""), 0, 0)});
  CHECK_THROWS_WITH(tp::trace_spd(bad, *r.counted, st), Catch::Contains("light"));
  CHECK_NOTHROW(tp::trace_spd(s, *r.counted, st));
}
