// Adversarial rays (tp/adversarial.hpp): the generator's classes and determinism, the checker's
// outcomes (invalid queries, a broken RSA caught), and zero disagreements for every reference
// RSA on small SPD scenes.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <rayprobe/rsa/registry.hpp>
#include <rayprobe/scene/spd/spd.hpp>
#include <rayprobe/tp/adversarial.hpp>

#include "rsa_check.hpp"

namespace {

using rayprobe::scene::ray;
namespace tp = rayprobe::tp;

bool same_bits(const ray& a, const ray& b) {
  return std::memcmp(&a.origin, &b.origin, sizeof a.origin) == 0 &&
         std::memcmp(&a.dir, &b.dir, sizeof a.dir) == 0 &&
         std::memcmp(&a.tmin, &b.tmin, sizeof a.tmin) == 0 &&
         std::memcmp(&a.tmax, &b.tmax, sizeof a.tmax) == 0;
}

// The reference RSAs in the settings the adversarial program checks by default.
const std::vector<std::string> reference_specs = tp::adversarial_reference_specs();

// A shooter that answers as naive but never sees object `hidden`: a broken RSA.
class hiding_shooter final : public rayprobe::rsa::shooter {
 public:
  hiding_shooter(std::shared_ptr<const rayprobe::scene::prepared_scene> s, std::uint32_t hidden)
      : s_(std::move(s)), hidden_(hidden) {}
  rayprobe::rsa::closest_hit closest(const ray& r, rayprobe::query_kind,
                                     const rayprobe::query_key&) const override {
    rayprobe::rsa::closest_hit best;
    ray q = r;
    for (std::uint32_t id = 0; id < s_->size(); ++id) {
      rayprobe::scene::hit h;
      if (id != hidden_ && s_->intersect(id, q, h) && (!best.found() || h.t < best.hit.t)) {
        best.id = id;
        best.hit = h;
        q.tmax = h.t;
      }
    }
    return best;
  }
  std::uint32_t occluded(const ray& r, rayprobe::query_kind k,
                         const rayprobe::query_key& key) const override {
    return closest(r, k, key).id;
  }
  std::string name() const override { return "hiding"; }

 private:
  std::shared_ptr<const rayprobe::scene::prepared_scene> s_;
  std::uint32_t hidden_;
};

}  // namespace

TEST_CASE("adversarial generator: every class on a scene with every kind, deterministic") {
  // rings has spheres, cylinders and a polygon; tetra has shared edges and vertices.
  for (const char* name : {"rings", "tetra"}) {
    INFO(name);
    const auto tc = rsa_check::spd_case(name, 1);
    const tp::adversarial_generator a(tc.source, *tc.prepared, 7), b(tc.source, *tc.prepared, 7);
    const tp::adversarial_generator other(tc.source, *tc.prepared, 8);
    if (std::string(name) == "rings") CHECK(a.classes().size() == tp::adversarial_class_count);
    if (std::string(name) == "tetra") {
      // No sphere, no cone.
      CHECK(a.classes().size() == tp::adversarial_class_count - 2);
    }
    std::set<int> seen;
    std::size_t differ = 0;
    const std::size_t n = 40 * a.classes().size();
    for (std::size_t i = 0; i < n; ++i) {
      const tp::adversarial_query q = a.query(i), r = b.query(i), s = other.query(i);
      seen.insert(static_cast<int>(q.cls));
      CHECK(q.cls == r.cls);
      CHECK(same_bits(q.ray, r.ray));
      differ += !same_bits(q.ray, s.ray);
      // Exactly the invalid class is invalid.
      CHECK(tp::invalid_query(q.ray) == (q.cls == tp::adversarial_class::invalid));
      // Query i does not depend on the queries before it.
      if (i % 37 == 0)
        CHECK(same_bits(tp::adversarial_generator(tc.source, *tc.prepared, 7).query(i).ray, q.ray));
    }
    CHECK(seen.size() == a.classes().size());
    CHECK(differ > n / 2);  // another seed, other rays
  }
}

TEST_CASE("adversarial generator: axis-parallel rays carry signed zeros") {
  const auto tc = rsa_check::spd_case("tetra", 1);
  const tp::adversarial_generator g(tc.source, *tc.prepared, 1);
  std::size_t plus = 0, minus = 0;
  for (std::size_t i = 0; i < 400 * g.classes().size(); ++i) {
    const auto q = g.query(i);
    if (q.cls != tp::adversarial_class::axis) continue;
    int zeros = 0;
    for (int k = 0; k < 3; ++k)
      if (q.ray.dir[k] == 0) {
        ++zeros;
        (std::signbit(q.ray.dir[k]) ? minus : plus) += 1;
      }
    CHECK(zeros >= 1);
  }
  CHECK(plus > 0);
  CHECK(minus > 0);
}

TEST_CASE("adversarial check: the invalid class is counted as invalid, never as a hit") {
  const auto tc = rsa_check::spd_case("balls", 1);
  const auto b = rayprobe::rsa::build("bvh", tc.prepared, &tc.source);
  const tp::adversarial_generator g(tc.source, *tc.prepared, 3);
  tp::adversarial_settings st;
  st.count = 100 * g.classes().size();
  const auto rep = tp::check_adversarial(*tc.prepared, g, {{b.name, b.timed, 1e-9, {}}}, st);
  REQUIRE(rep.rsas.size() == 1);
  const auto& inv = rep.rsas[0].by_class[static_cast<std::size_t>(tp::adversarial_class::invalid)];
  CHECK(inv.queries == 100);
  CHECK(inv.invalid == 100);
  CHECK(inv.naive_hits == 0);
  CHECK(rep.rsas[0].total.invalid == 100);  // no other class is invalid
  CHECK(rep.rsas[0].total.queries == st.count);
  CHECK(rep.rsas[0].total.agreements + rep.rsas[0].total.ties + rep.rsas[0].total.invalid +
            rep.rsas[0].total.disagreements ==
        st.count);
}

TEST_CASE(
    "adversarial check: an RSA that loses an object is caught, and a refused query disagrees") {
  const auto tc = rsa_check::spd_case("balls", 1);
  const tp::adversarial_generator g(tc.source, *tc.prepared, 5);
  tp::adversarial_settings st;
  st.count = 50 * g.classes().size();
  std::vector<tp::adversarial_rsa> rsas;
  rsas.push_back({"hiding", std::make_shared<hiding_shooter>(tc.prepared, 0), 1e-9, {}});
  // Accepts nothing: every valid query is refused (a disagreement), every invalid one rejected.
  const auto b = rayprobe::rsa::build("naive", tc.prepared, &tc.source);
  rsas.push_back({"refuses", b.timed, 1e-9, [](const ray&) { return false; }});
  const auto rep = tp::check_adversarial(*tc.prepared, g, rsas, st, "balls:1");
  CHECK(rep.rsas[0].total.disagreements > 10);
  CHECK(rep.rsas[0].total.invalid == 50);
  REQUIRE_FALSE(rep.rsas[0].examples.empty());
  CHECK(rep.rsas[0].examples[0].disagreement);
  CHECK(rep.rsas[1].total.refused == st.count - 50);
  CHECK(rep.rsas[1].total.disagreements == st.count - 50);
  CHECK(rep.rsas[1].total.rejected == 50);
  const std::string table = tp::adversarial_table({rep}, true, "csv");
  CHECK(table.find("balls:1,hiding,all,") != std::string::npos);
  CHECK(table.find("balls:1,refuses,invalid,50,0,0,50,0,") != std::string::npos);
}

TEST_CASE("adversarial check: an object grazed within the tolerance may be missed, a hit one not") {
  // Rays along +x from x = -5. A: a unit sphere at the origin, grazed 1e-12 inside its top. C: a
  // unit sphere at x = 2.5 whose bottom lies half a tolerance δ above A's top, missed by the ray
  // but met by the ray moved up by δ. B: a unit sphere at x = 5 the ray passes through. An RSA
  // answering B missed A within δ: a tie, though no moved ray's closest hit is B (moved up it is
  // C, else A). Missing A where the ray passes through it is a disagreement.
  namespace sc = rayprobe::scene;
  const double tol = 1e-9;
  auto make = [](double c_bottom) {
    sc::scene s;
    s.materials.push_back({});
    s.objects.push_back({sc::sphere{{0, 0, 0}, 1}, 0});
    s.objects.push_back({sc::sphere{{5, 0, 0.95}, 1}, 0});
    s.objects.push_back({sc::sphere{{2.5, 0, c_bottom + 1}, 1}, 0});
    return s;
  };
  const double d0 = sc::prepared_scene(make(1)).scene_bounds().diagonal();
  const double delta = tol * (d0 + 5);  // the judge's δ: tol·(D + M), M = 5 from the origin
  const sc::scene s = make(1 + 0.5 * delta);
  const auto p = std::make_shared<const sc::prepared_scene>(s);
  const rayprobe::rsa::naive oracle(p);
  const double diagonal = p->scene_bounds().diagonal();
  using rayprobe::tp::detail::adv_judge;
  using rayprobe::tp::detail::adv_outcome;
  rayprobe::rsa::closest_hit b;
  b.id = 1;
  const ray graze{{-5, 0, 1 - 1e-12}, {1, 0, 0}, 0, sc::infinity};
  adv_judge g1(*p, oracle, graze, diagonal);
  REQUIRE(g1.want().id == 0);
  REQUIRE(p->intersect(1, graze, b.hit));
  REQUIRE_FALSE(p->occludes(2, graze));
  ray up = graze;
  up.origin.z += delta;
  rayprobe::no_counts nc;
  REQUIRE(oracle.closest(up, nc).id == 2);  // the old rule alone would not explain B
  CHECK(g1.closest(b, tol) == adv_outcome::tie);
  // Answering "no hit" is not explained: B is hit through its body.
  CHECK(g1.any(rayprobe::rsa::no_object, tol, {}, false) == adv_outcome::disagree);
  // Through A's body (z = 0.9): missing A is a disagreement, at 1e-9 and at 1e-4.
  const ray through{{-5, 0, 0.9}, {1, 0, 0}, 0, sc::infinity};
  adv_judge g2(*p, oracle, through, diagonal);
  REQUIRE(g2.want().id == 0);
  REQUIRE(p->intersect(1, through, b.hit));
  CHECK(g2.closest(b, tol) == adv_outcome::disagree);
  CHECK(g2.closest(b, 1e-4) == adv_outcome::disagree);
}

TEST_CASE("adversarial distances: segments, polygons and sphere surfaces") {
  namespace sc = rayprobe::scene;
  using sc::vec3;
  using namespace rayprobe::tp::detail;
  // Skew segments: the x-axis piece and a piece along y at height 2 cross above each other.
  CHECK(std::sqrt(segment_distance2({-1, 0, 0}, {1, 0, 0}, {0, -1, 2}, {0, 1, 2})) == Approx(2.0));
  // The same lines, but the second segment ends before the crossing: an end point is nearest.
  CHECK(std::sqrt(segment_distance2({-1, 0, 0}, {1, 0, 0}, {0, 1, 2}, {0, 3, 2})) ==
        Approx(std::sqrt(5.0)));
  // Parallel segments, 3 apart, overlapping in x.
  CHECK(std::sqrt(segment_distance2({0, 0, 0}, {2, 0, 0}, {1, 3, 0}, {4, 3, 0})) == Approx(3.0));
  // A unit square in z = 0.
  const std::vector<vec3> square = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  CHECK(segment_polygon_distance({0.5, 0.5, -1}, {0.5, 0.5, 1}, square) == 0);  // crosses
  CHECK(segment_polygon_distance({0.5, 0.5, 0.25}, {0.2, 0.2, 2}, square) == Approx(0.25));
  CHECK(segment_polygon_distance({2, 0.5, -1}, {2, 0.5, 1}, square) == Approx(1.0));  // beside
  CHECK(segment_polygon_distance({1.5, -1, 0}, {1.5, 2, 0}, square) == Approx(0.5));  // in plane
  // An L-shaped (non-convex) polygon: its notch is not part of it.
  const std::vector<vec3> ell = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
  CHECK(segment_polygon_distance({1.75, 1.75, -1}, {1.75, 1.75, 1}, ell) == Approx(0.75));
  CHECK(segment_polygon_distance({0.5, 1.5, -1}, {0.5, 1.5, 1}, ell) == 0);
  // Sphere surfaces: passing outside, through, and wholly inside.
  const sc::sphere ball{{0, 0, 0}, 1};
  CHECK(segment_sphere_distance({-5, 0, 1.5}, {5, 0, 1.5}, ball) == Approx(0.5));
  CHECK(segment_sphere_distance({-5, 0, 0.5}, {5, 0, 0.5}, ball) == 0);
  CHECK(segment_sphere_distance({-0.1, 0, 0}, {0.2, 0, 0}, ball) == Approx(0.8));
  // In the plane of a face, within tolerance; a tilted ray is not.
  const sc::shape face = sc::polygon{square};
  CHECK(in_face_plane(face, ray{{-1, 0.5, 0}, {1, 0, 0}, 0, 10}, 1e-9, 1e-9));
  CHECK_FALSE(in_face_plane(face, ray{{-1, 0.5, 0}, {1, 0, 1e-3}, 0, 10}, 1e-4, 1e-9));
  CHECK_FALSE(in_face_plane(face, ray{{-1, 0.5, 1e-3}, {1, 0, 0}, 0, 10}, 1e-4, 1e-4));
  CHECK_FALSE(in_face_plane(sc::shape{ball}, ray{{-1, 0.5, 0}, {1, 0, 0}, 0, 10}, 1e-4, 1e-4));
}

TEST_CASE("adversarial check: a float RSA may name a face it grazes, not one it misses") {
  // Two thin triangles of the plane z = 0 sharing the vertex (0, 0, 0), both on its y > 0 side,
  // and a far square at z = -10. A ray from above passes 1e-4 beside the vertex, outside both;
  // an RSA in float names triangle 0: the exact test misses it and so does every ray moved by δ
  // (about 3e-3 here) along an axis, but the ray passes within δ of it: a tie at tol 1e-4. The
  // same answer for a ray 0.01 beside the vertex is a disagreement.
  namespace sc = rayprobe::scene;
  sc::scene s;
  s.materials.push_back({});
  s.objects.push_back({sc::polygon{{{0, 0, 0}, {1, 0.1, 0}, {1, 0.2, 0}}}, 0});
  s.objects.push_back({sc::polygon{{{0, 0, 0}, {-1, 0.2, 0}, {-1, 0.1, 0}}}, 0});
  s.objects.push_back({sc::polygon{{{-9, -9, -10}, {9, -9, -10}, {9, 9, -10}, {-9, 9, -10}}}, 0});
  const auto p = std::make_shared<const sc::prepared_scene>(s);
  const rayprobe::rsa::naive oracle(p);
  const double diagonal = p->scene_bounds().diagonal();
  using rayprobe::tp::detail::adv_judge;
  using rayprobe::tp::detail::adv_outcome;
  std::vector<sc::shape> shapes;
  for (const auto& o : s.objects) shapes.push_back(o.geometry);
  const double tol = 1e-4;
  const ray vertex{{0, -1 - 1e-4, 5}, {0, 0.2, -1}, 0, sc::infinity};
  adv_judge g(*p, oracle, vertex, diagonal, &shapes);
  REQUIRE(g.want().id == 2);
  REQUIRE_FALSE(p->occludes(0, vertex));
  rayprobe::rsa::closest_hit named;
  named.id = 0;
  named.hit.t = 5;  // beside the vertex
  CHECK(g.any(0, tol, named, false) == adv_outcome::tie);
  CHECK(g.closest(named, tol) == adv_outcome::tie);
  // Without the shapes the judge has only the moved rays, which all miss triangle 0 here.
  adv_judge blind(*p, oracle, vertex, diagonal);
  CHECK(blind.any(0, tol, named, false) == adv_outcome::disagree);
  // A ray 0.01 beside the vertex is no graze.
  const ray beside{{0, -1.01, 5}, {0, 0.2, -1}, 0, sc::infinity};
  adv_judge h(*p, oracle, beside, diagonal, &shapes);
  CHECK(h.any(0, tol, named, false) == adv_outcome::disagree);
  CHECK(h.closest(named, tol) == adv_outcome::disagree);

  // In the plane z = 0 along +x at y = 0.15: it runs over triangle 1 (x in [-1, -0.75]) and
  // triangle 0 (x in [0.75, 1]). A float RSA naming triangle 0 at a meaningless distance is a
  // tie: the faces hold the ray, and nothing that cannot be missed comes first.
  const ray inplane{{-2, 0.15, 0}, {1, 0, 0}, 0, sc::infinity};
  adv_judge k(*p, oracle, inplane, diagonal, &shapes);
  named.hit.t = 0.5;  // nowhere near triangle 0, as a ratio of two rounding errors may say
  CHECK(k.closest(named, tol) == adv_outcome::tie);
  // A tilted ray is no longer in the plane: the same answer disagrees.
  const ray tilted{{-2, 0.15, 0.01}, {1, 0, -0.005}, 0, sc::infinity};
  adv_judge m(*p, oracle, tilted, diagonal, &shapes);
  CHECK(m.closest(named, tol) == adv_outcome::disagree);
}

TEST_CASE("adversarial check: counts do not depend on the thread count", "[threads]") {
  const auto tc = rsa_check::spd_case("tetra", 1);
  const auto k = rayprobe::rsa::build("kdtree", tc.prepared, &tc.source);
  const tp::adversarial_generator g(tc.source, *tc.prepared, 11);
  tp::adversarial_settings one, two;
  one.count = two.count = 3000;
  two.threads = 2;
  const auto a = tp::check_adversarial(*tc.prepared, g, {{k.name, k.timed, 1e-9, {}}}, one);
  const auto b = tp::check_adversarial(*tc.prepared, g, {{k.name, k.timed, 1e-9, {}}}, two);
  CHECK(tp::adversarial_table({a}, true, "csv") == tp::adversarial_table({b}, true, "csv"));
  REQUIRE(a.rsas[0].examples.size() == b.rsas[0].examples.size());
  for (std::size_t i = 0; i < a.rsas[0].examples.size(); ++i)
    CHECK(a.rsas[0].examples[i].text == b.rsas[0].examples[i].text);
}

TEST_CASE("adversarial rays: no reference RSA disagrees with naive on small SPD scenes") {
  // With cones too (jacks, rings, tree): the cone test conditions rays from far away and tiny or
  // huge directions, whose quadratic otherwise cancels to noise and gives roots the RSAs then
  // disagree on.
  for (const char* scene :
       {"tetra", "balls", "gears", "mount", "sombrero", "jacks", "rings", "tree"}) {
    const auto tc = rsa_check::spd_case(scene, 1);
    const tp::adversarial_generator g(tc.source, *tc.prepared, 1);
    std::vector<tp::adversarial_rsa> rsas;
    std::vector<rayprobe::rsa::built_rsa> built;
    for (const std::string& spec : reference_specs) {
      built.push_back(rayprobe::rsa::build(spec, tc.prepared, &tc.source));
      rsas.push_back({built.back().name, built.back().timed, 1e-9, {}});
    }
    tp::adversarial_settings st;
    st.count = 60 * g.classes().size();
    st.threads = 2;
    const auto rep = tp::check_adversarial(*tc.prepared, g, rsas, st, scene);
    for (const auto& r : rep.rsas) {
      std::string examples;
      for (const auto& e : r.examples) examples += "\n" + e.text;
      INFO(scene << " " << r.name << examples);
      CHECK(r.total.disagreements == 0);
      CHECK(r.total.queries == st.count);
      CHECK(r.total.invalid == 60);
      // Ties are the exception, not the rule.
      CHECK(r.total.ties * 20 < st.count);
    }
    // The counted run of each RSA answers as its uncounted one, with counts that fit its answers
    // (rsa_check), on the same queries.
    std::vector<ray> rays;
    for (std::size_t i = 0; i < 20 * g.classes().size(); ++i) rays.push_back(g.query(i).ray);
    for (const auto& b : built) {
      const auto res = rsa_check::check_against_naive(*tc.prepared, b, rays);
      INFO(scene << " " << b.name << ": " << res.summary());
      CHECK(res.counts_mismatch == 0);
      CHECK(res.count_violations == 0);
    }
  }
}

TEST_CASE("kd-tree: a ray through a shared vertex on a leaf corner is not lost to rounding") {
  // Adversarial queries that the kd-tree answered "miss" (mount, sombrero: through a mesh vertex
  // that perfect splits put on leaf corners) or with a farther object (gears: through a polygon's
  // corner), before the plane test took both children within a few ulps of position.
  struct regression {
    const char* scene;
    int size;
    const char* spec;
    ray r;
  };
  auto make = [](rayprobe::scene::vec3 o, rayprobe::scene::vec3 d, double tmax) {
    ray r;
    r.origin = o;
    r.dir = d;
    r.tmax = tmax;
    return r;
  };
  const regression cases[] = {
      {"mount", 2, "kdtree",
       make({0x1.807443ce5b2ep-1, -0x1.1401fc84b8c6ep-1, -0x1.5d64852f87d8p-1},
            {-0x1.927e430f8ea2p-1, 0x1.5ae9fa497aeafp-2, 0x1.08ae444e96828p-1},
            rayprobe::scene::infinity)},
      {"sombrero", 2, "kdtree",
       make({0x0p+0, 0x1.4p+2, -0x1p+3},
            {0x1.10b24317bdcfp-24, -0x1.0c6f7a0b5e2d7p-17, 0x1.83bd7765c1e3dp-18},
            0x1.93e5939a08ceap+99)},
      {"gears", 2, "kdtree:clip=box",
       make({0x1.8b297de7d86bbp-1, 0x1.b3b3348857579p-1, 0x1p+0},
            {-0x1.b05b2484dfap-6, 0x1.2ebd2bbc0a42p-6, 0x0p+0}, rayprobe::scene::infinity)},
      // The hit lies an ulp outside the polygon's box, on a leaf corner: 18 ulps of t away.
      {"gears", 2, "kdtree",
       make({0x1.6512b8a80153dp-1, -0x1.f1895a859fb7bp-1, 0x1p+0},
            {-0x1.bf3ca99c70e4p-6, 0x1.53430b8736e1p-5, 0x0p+0}, rayprobe::scene::infinity)},
  };
  for (const regression& c : cases) {
    INFO(c.scene << " " << c.spec);
    const auto tc = rsa_check::spd_case(c.scene, c.size);
    const rayprobe::rsa::naive oracle(tc.prepared);
    const rayprobe::rsa::kdtree kd(tc.prepared, rayprobe::rsa::settings(c.spec), tc.source);
    rayprobe::no_counts n;
    const auto want = oracle.closest(c.r, n);
    REQUIRE(want.found());
    CHECK(kd.closest(c.r, n).id == want.id);
    CHECK(kd.occluded(c.r, n) != rayprobe::rsa::no_object);
  }
}
