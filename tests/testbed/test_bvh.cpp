// The BVH RSA: agreement with naive on every SPD scene and on awkward scenes and rays, its
// structure (census, boxes, leaves, references), its counts, its settings.

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdio>
#include <rayprobe/probe/timer.hpp>
#include <rayprobe/rsa/bvh.hpp>
#include <thread>

#include "rsa_check.hpp"

using namespace rayprobe;
using rayprobe::scene::vec3;

namespace {

std::shared_ptr<const scene::prepared_scene> prepare(const scene::scene& s) {
  return std::make_shared<const scene::prepared_scene>(s);
}

/// The box of child k of a pair.
scene::aabb child_box(const rsa::bvh_pair& p, int k) {
  return scene::aabb{vec3(p.box[0][k], p.box[1][k], p.box[2][k]),
                     vec3(p.box[0][2 + k], p.box[1][2 + k], p.box[2][2 + k])};
}

bool holds(const scene::aabb& outer, const scene::aabb& inner) {
  for (int i = 0; i < 3; ++i)
    if (!(outer.lo[i] <= inner.lo[i] && inner.hi[i] <= outer.hi[i])) return false;
  return true;
}

/// The box of slot k of a 4-wide node.
scene::aabb slot_box(const rsa::bvh4_node& n, int k) {
  return scene::aabb{vec3(n.box[0][0][k], n.box[1][0][k], n.box[2][0][k]),
                     vec3(n.box[0][1][k], n.box[1][1][k], n.box[2][1][k])};
}

/// Structure checks: census identities, every id referenced once, boxes nested, leaf sizes, and
/// every inner node reached once from the root; for width 4, two to four children per node and
/// empty slots truly empty.
void check_structure(const rsa::bvh& b, std::size_t n, std::uint32_t max_leaf) {
  const census c = b.census();
  const bool wide = b.width() == 4;
  if (!wide) CHECK(c.NE == c.NG + 1);
  CHECK(c.NER == n);
  CHECK(c.NEE == (n == 0 ? 1u : 0u));
  CHECK(c.NG == (wide ? b.nodes4().size() : b.pairs().size()));
  CHECK(b.depth() < rsa::detail::bvh_stack_size);
  if (n == 0) return;
  const std::size_t inner = wide ? b.nodes4().size() : b.pairs().size();
  std::vector<int> seen(n, 0), reached(inner, 0);
  std::size_t bad_box = 0, bad_leaf = 0, bad_slots = 0, leaves = 0;
  struct slot {
    scene::aabb box;
    std::uint32_t child, count;
  };
  std::vector<slot> todo;
  if (wide)
    todo.push_back({slot_box(b.root4(), 0), b.root4().child[0], b.root4().count[0]});
  else
    todo.push_back({child_box(b.root(), 0), b.root().child[0], b.root().count[0]});
  while (!todo.empty()) {
    const slot s = todo.back();
    todo.pop_back();
    if (s.count != 0) {
      ++leaves;
      bad_leaf += s.count > max_leaf;
      for (std::uint32_t i = s.child; i < s.child + s.count; ++i) {
        const std::uint32_t id = b.refs()[i];
        ++seen[id];
        bad_box += !holds(s.box, b.scene().bounds(id));
      }
    } else if (wide) {
      const auto& q = b.nodes4()[s.child];
      ++reached[s.child];
      int used = 0;
      for (int k = 0; k < 4; ++k) {
        const scene::aabb box = slot_box(q, k);
        if (!(box.lo.x <= box.hi.x)) {  // an empty slot: after the used ones, linking nothing
          bad_slots += q.child[k] != 0 || q.count[k] != 0 || k < 2;
          continue;
        }
        bad_slots += used != k;
        ++used;
        bad_box += !holds(s.box, box);
        todo.push_back({box, q.child[k], q.count[k]});
      }
    } else {
      const auto& q = b.pairs()[s.child];
      ++reached[s.child];
      for (int k = 0; k < 2; ++k) {
        bad_box += !holds(s.box, child_box(q, k));
        todo.push_back({child_box(q, k), q.child[k], q.count[k]});
      }
    }
  }
  CHECK(bad_box == 0);
  CHECK(bad_leaf == 0);
  CHECK(bad_slots == 0);
  CHECK(leaves == c.NE);
  CHECK(std::count(seen.begin(), seen.end(), 1) == static_cast<long>(n));
  CHECK(std::count(reached.begin(), reached.end(), 1) == static_cast<long>(reached.size()));
}

}  // namespace

TEST_CASE("bvh: agrees with naive on every SPD scene", "[bvh][spd]") {
  const std::pair<const char*, int> scenes[] = {
      {"balls", 2}, {"gears", 1},    {"jacks", 2},  {"lattice", 2}, {"mount", 3},
      {"rings", 2}, {"sombrero", 1}, {"teapot", 3}, {"tetra", 3},   {"tree", 5}};
  for (const auto& [name, size] : scenes)
    for (const char* spec : {"bvh", "bvh:width=2"}) {
      const auto tc = rsa_check::spd_case(name, size);
      const rsa::bvh b(tc.prepared, rsa::settings(spec));
      INFO(name << " " << size << ", " << tc.prepared->size() << " objects, " << spec);
      check_structure(b, tc.prepared->size(), 8);
      const auto rays = rsa_check::test_rays(tc, 200, 11);
      const auto res = rsa_check::check_against_naive(*tc.prepared, b, rays);
      INFO(res.summary());
      CHECK(res.ok());
      CHECK(res.hits > 0);
      CHECK(res.closest.ties == 0);
      // Culling works: fewer tests than naive's N per query.
      CHECK(res.tests < 2 * res.queries * tc.prepared->size());
    }
}

TEST_CASE("bvh: settings change the tree, not the answers", "[bvh]") {
  const auto tc = rsa_check::spd_case("rings", 2);
  const auto rays = rsa_check::test_rays(tc, 150, 5);
  for (const char* spec :
       {"bvh:leaf=1", "bvh:leaf=64,ct=0.1", "bvh:bins=2", "bvh:ct=0,ci=5", "bvh:ct=100",
        "bvh:leaf=1,width=2", "bvh:leaf=64,ct=0.1,width=2", "bvh:ct=100,width=2"}) {
    const rsa::settings set(spec);
    const rsa::bvh b(tc.prepared, set);
    INFO(b.name());
    check_structure(b, tc.prepared->size(), static_cast<std::uint32_t>(set.get_int("leaf", 8)));
    const auto res = rsa_check::check_against_naive(*tc.prepared, b, rays);
    INFO(res.summary());
    CHECK(res.ok());
  }
  // Costly steps make fewer, larger leaves (up to the cap).
  const rsa::bvh cheap(tc.prepared, rsa::settings("bvh:ct=0.01,leaf=64"));
  const rsa::bvh dear(tc.prepared, rsa::settings("bvh:ct=20,leaf=64"));
  CHECK(dear.census().NE < cheap.census().NE);
  const rsa::bvh one(tc.prepared, rsa::settings("bvh:leaf=1"));
  CHECK(one.census().NE == tc.prepared->size());
}

TEST_CASE("bvh: name and settings errors", "[bvh]") {
  const auto tc = rsa_check::spd_case("tetra", 1);
  CHECK(rsa::bvh(tc.prepared).name() == "bvh:width=4,ct=0.5,ci=1,leaf=8,bins=16");
  CHECK(rsa::bvh(tc.prepared, rsa::settings("bvh:leaf=4,ci=2,width=2")).name() ==
        "bvh:width=2,ct=1,ci=2,leaf=4,bins=16");
  CHECK_THROWS_WITH(rsa::bvh(tc.prepared, rsa::settings("bvh:width=3")),
                    Catch::Contains("width must be 2 or 4, got 3"));
  CHECK_THROWS_WITH(rsa::bvh(tc.prepared, rsa::settings("bvh:width=8")),
                    Catch::Contains("width must be in [2, 4], got 8"));
  CHECK_THROWS_WITH(rsa::bvh(tc.prepared, rsa::settings("bvh:leaf=0")),
                    "[rayprobe.rsa] 'bvh:leaf=0': leaf must be in [1, 65535], got 0");
  CHECK_THROWS_WITH(rsa::bvh(tc.prepared, rsa::settings("bvh:ci=0")),
                    Catch::Contains("ci must be > 0"));
  CHECK_THROWS_WITH(rsa::bvh(tc.prepared, rsa::settings("bvh:ct=abc")),
                    Catch::Contains("expected a number for ct, got 'abc'"));
  CHECK_THROWS_WITH(rsa::bvh(tc.prepared, rsa::settings("bvh:depth=3")),
                    "[rayprobe.rsa] 'bvh:depth=3': unknown key 'depth' for bvh (known: width, ct, "
                    "ci, leaf, bins)");
  CHECK_THROWS_AS(rsa::bvh(nullptr), usage_error);
}

TEST_CASE("bvh: coincident objects, ties to the lower id, forced splits", "[bvh]") {
  // 40 copies of one sphere and 40 of one triangle: every centroid coincides, so leaves are forced
  // by median splits; every query is a tie that must go to the lowest id.
  scene::scene s;
  scene::builder bld(s);
  for (int i = 0; i < 40; ++i) {
    bld.add(scene::sphere{vec3(0, 0, 0), 1});
    bld.add(scene::polygon{{vec3(-1, -1, 2), vec3(1, -1, 2), vec3(0, 1, 2)}});
  }
  const auto p = prepare(s);
  const rsa::bvh b(p, rsa::settings("bvh:leaf=3"));
  check_structure(b, p->size(), 3);
  scene::ray r;
  r.origin = vec3(0, 0, 5);
  r.dir = vec3(0, 0, -1);
  query_counts c;
  const auto h = b.closest(r, c);
  REQUIRE(h.found());
  CHECK(h.id == 1);  // the first triangle, at t = 3
  CHECK(h.hit.t == Approx(3.0));
  r.origin = vec3(0, 0, -5);
  r.dir = vec3(0, 0, 1);
  CHECK(b.closest(r, c).id == 0);  // the first sphere, at t = 4

  rsa_check::test_case tc{s, p};
  const auto res = rsa_check::check_against_naive(*p, b, rsa_check::test_rays(tc, 100, 3));
  INFO(res.summary());
  CHECK(res.ok());
  CHECK(res.closest.ties == 0);
}

TEST_CASE("bvh: axis-aligned rays along box faces and shared edges", "[bvh]") {
  // A grid of unit squares (two triangles each) in z = 0 plus unit cubes' worth of spheres: rays
  // with zero direction components, starting on box planes, grazing shared edges.
  scene::scene s;
  scene::builder bld(s);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      const vec3 a(i, j, 0), b(i + 1, j, 0), c(i + 1, j + 1, 0), d(i, j + 1, 0);
      bld.add(scene::polygon{{a, b, c}});
      bld.add(scene::polygon{{a, c, d}});
      bld.add(scene::sphere{vec3(i + 0.5, j + 0.5, 1.0), 0.5});
    }
  const auto p = prepare(s);
  const rsa::bvh b(p, rsa::settings("bvh:leaf=2"));
  std::vector<scene::ray> rays;
  for (int i = 0; i <= 12; ++i)
    for (int j = 0; j <= 12; ++j) {
      const double x = i * 0.5, y = j * 0.5;
      for (const vec3 d : {vec3(0, 0, -1), vec3(0, 0, 1), vec3(1, 0, 0), vec3(0, 1, 0),
                           vec3(-1, 0, 0), vec3(0, -1, 0), vec3(1, 1, 0), vec3(1, 0, -1)}) {
        for (const double z : {-1.0, 0.0, 0.5, 1.0, 1.5, 3.0}) {
          scene::ray r;
          r.origin = vec3(x, y, z);
          r.dir = d;
          rays.push_back(r);
          r.origin = vec3(x - 1, y - 1, z);  // from outside the scene box
          rays.push_back(r);
        }
      }
    }
  const auto res = rsa_check::check_against_naive(*p, b, rays);
  INFO(res.summary());
  CHECK(res.ok());
  CHECK(res.hits > 100);
}

TEST_CASE("bvh: empty and one-object scenes, unusable rays", "[bvh]") {
  const scene::scene empty;
  const rsa::bvh e(prepare(empty));
  CHECK(e.census() == census{0, 1, 1, 0});
  query_counts c;
  CHECK_FALSE(e.closest(scene::ray{}, c).found());
  CHECK(e.occluded(scene::ray{}, c) == rsa::no_object);
  CHECK(c.steps == 0);

  scene::scene one;
  scene::builder(one).add(scene::sphere{vec3(0, 0, -3), 1});
  const rsa::bvh b(prepare(one));
  CHECK(b.census() == census{0, 1, 0, 1});
  query_counts q;
  const auto h = b.closest(scene::ray{}, q);
  CHECK(h.id == 0);
  CHECK(q.steps == 1);
  CHECK(q.elementary_steps == 1);
  CHECK(q.tests == 1);

  scene::ray bad;
  bad.dir = vec3(0, std::nan(""), -1);
  query_counts n;
  CHECK_FALSE(b.closest(bad, n).found());
  CHECK(b.occluded(bad, n) == rsa::no_object);
  scene::ray inverted;
  inverted.tmin = 2;
  inverted.tmax = 1;
  CHECK_FALSE(b.closest(inverted, n).found());
  CHECK(n.tests == 0);
  scene::ray miss;
  miss.dir = vec3(0, 1, 0);
  query_counts m;
  CHECK_FALSE(b.closest(miss, m).found());
  CHECK(m.steps == 0);  // the root box is missed before any step
}

TEST_CASE("bvh: counts of a query follow the traversal", "[bvh]") {
  // Two far-apart clusters: a ray through one cluster only never enters the other.
  scene::scene s;
  scene::builder bld(s);
  for (int i = 0; i < 8; ++i) bld.add(scene::sphere{vec3(i * 3.0, 0, 0), 1});
  for (int i = 0; i < 8; ++i) bld.add(scene::sphere{vec3(i * 3.0, 100, 0), 1});
  const auto p = prepare(s);
  const rsa::bvh b(p, rsa::settings("bvh:leaf=1"));
  scene::ray r;
  r.origin = vec3(-5, 0, 0);
  r.dir = vec3(1, 0, 0);
  query_counts c;
  const auto h = b.closest(r, c);
  CHECK(h.id == 0);
  CHECK(c.tests >= 1);
  CHECK(c.tests < 8);  // front-to-back order with culling stops early
  CHECK(c.steps > c.elementary_steps);
  CHECK(c.empty_steps == 0);
  query_counts a;
  CHECK(b.occluded(r, a) != rsa::no_object);
  CHECK(a.successes == 1);
  r.tmax = 1.0;  // stops before the first sphere (t = 4)
  query_counts z;
  CHECK(b.occluded(r, z) == rsa::no_object);
  CHECK(z.tests == 0);
}

TEST_CASE("bvh: concurrent queries give the same answers", "[bvh][threads]") {
  const auto tc = rsa_check::spd_case("gears", 1);
  const auto b = std::make_shared<const rsa::bvh>(tc.prepared);
  const auto rays = rsa_check::test_rays(tc, 200, 21);
  auto run = [&](std::vector<std::uint32_t>& ids) {
    for (const auto& r : rays) {
      no_counts c;
      ids.push_back(b->closest(r, c).id);
      ids.push_back(b->occluded(r, c));
    }
  };
  std::vector<std::uint32_t> x, y, z;
  std::thread t1([&] { run(x); });
  std::thread t2([&] { run(y); });
  run(z);
  t1.join();
  t2.join();
  CHECK(x == z);
  CHECK(y == z);
  const auto built = rsa::make_built(b, 0.0);
  const auto res = rsa_check::check_against_naive(*tc.prepared, built, rays);
  INFO(res.summary());
  CHECK(res.ok());
}

// Throughput on the SPD scenes at the paper's sizes; hidden (run it in a Release build with
// `testbed_tests "[bench]"`), printed, never asserted on time.
TEST_CASE("bvh: throughput on SPD scenes at paper size", "[.][bench]") {
  std::printf("%-9s %6s %8s %6s | %-7s %7s %10s %6s %6s\n", "scene", "N", "TB ms", "NE", "rays",
              "count", "Mq/s", "NTS", "NIT");
  for (const auto& e : scene::spd::catalogue()) {
    const auto tc = rsa_check::spd_case(e.name, e.paper_size);
    std::shared_ptr<const rsa::bvh> b;
    double tb = 1e30;
    for (int i = 0; i < 3; ++i) {
      stopwatch<thread_cpu_clock> w;
      b = std::make_shared<const rsa::bvh>(tc.prepared);
      tb = std::min(tb, w.seconds());
    }
    struct set {
      const char* name;
      std::vector<scene::ray> rays;
      bool shadow;
    };
    const set sets[] = {
        {"random", rsa_check::random_rays(tc.prepared->scene_bounds(), 200000, 1), false},
        {"view", rsa_check::view_rays(tc.source.camera, 513), false},
        {"shadow",
         rsa_check::shadow_rays(*tc.prepared, tc.source.lights,
                                rsa_check::view_rays(tc.source.camera, 257)),
         true}};
    for (const set& s : sets) {
      std::uint64_t steps = 0, tests = 0, counted_sum = 0;
      for (const auto& r : s.rays) {
        query_counts c;
        counted_sum += s.shadow ? b->occluded(r, c) : b->closest(r, c).id;
        steps += c.steps;
        tests += c.tests;
      }
      double t = 1e30;
      std::uint64_t sum = 0;
      for (int i = 0; i < 3; ++i) {
        sum = 0;
        stopwatch<thread_cpu_clock> w;
        for (const auto& r : s.rays) {
          no_counts c;
          sum += s.shadow ? b->occluded(r, c) : b->closest(r, c).id;
        }
        t = std::min(t, w.seconds());
      }
      CHECK(sum == counted_sum);
      const double n = static_cast<double>(s.rays.size());
      std::printf("%-9s %6zu %8.2f %6llu | %-7s %7zu %10.3f %6.1f %6.2f\n", e.name,
                  tc.prepared->size(), tb * 1e3, static_cast<unsigned long long>(b->census().NE),
                  s.name, s.rays.size(), n / t * 1e-6, steps / n, tests / n);
    }
  }
}

TEST_CASE("bvh: coordinates beyond float range and far below it", "[bvh]") {
  for (const double scale : {1e60, 1e-60, 1e30}) {  // float: max 3.4e38, least 1.4e-45
    scene::scene s;
    scene::builder bld(s);
    rsa_check::rng g(17);
    for (int i = 0; i < 60; ++i) {
      const vec3 c(g.uniform(-10, 10), g.uniform(-10, 10), g.uniform(-10, 10));
      if (i % 2)
        bld.add(scene::sphere{c * scale, g.uniform(0.2, 2) * scale});
      else
        bld.add(
            scene::polygon{{c * scale, (c + vec3(1, 0, 0)) * scale, (c + vec3(0, 1, 1)) * scale}});
    }
    const auto p = prepare(s);
    for (const char* spec : {"bvh:leaf=2", "bvh:leaf=2,width=2"}) {
      const rsa::bvh b(p, rsa::settings(spec));
      check_structure(b, p->size(), 2);
      rsa_check::test_case tc{s, p};
      tc.source.camera.from = vec3(0, 0, 40) * scale;
      tc.source.camera.at = vec3(0);
      const auto res = rsa_check::check_against_naive(*p, b, rsa_check::test_rays(tc, 200, 4));
      INFO("scale " << scale << ", " << spec << ": " << res.summary());
      CHECK(res.ok());
      CHECK(res.hits > 20);
    }
  }
}

TEST_CASE("bvh: a 4-wide node enters the children it meets nearest first", "[bvh]") {
  // A row of 16 unit spheres along x, one per leaf: a ray along the row from either end meets
  // every leaf box, and front-to-back order tests only the nearest sphere (the others' boxes
  // start beyond its hit and are culled). Out of order, a farther sphere is tested first.
  scene::scene s;
  scene::builder bld(s);
  for (int i = 0; i < 16; ++i) bld.add(scene::sphere{vec3(i * 3.0, 0, 0), 1});
  const auto p = prepare(s);
  for (const char* spec : {"bvh:leaf=1", "bvh:leaf=1,width=2"}) {
    const rsa::bvh b(p, rsa::settings(spec));
    INFO(b.name());
    for (const int dir : {1, -1}) {
      scene::ray r;
      r.origin = vec3(dir > 0 ? -5.0 : 50.0, 0.01, -0.02);
      r.dir = vec3(dir, 0, 0);
      query_counts c;
      const auto h = b.closest(r, c);
      CHECK(h.id == (dir > 0 ? 0u : 15u));
      CHECK(c.tests == 1);
      CHECK(c.elementary_steps == 1);
    }
  }
  // The same with a bent row, so that the entry distances differ in every node's order.
  scene::scene z;
  scene::builder bz(z);
  for (int i = 0; i < 64; ++i) bz.add(scene::sphere{vec3(i * 3.0, (i % 4) * 0.01, 0), 1});
  const auto pz = prepare(z);
  const rsa::bvh wide(pz, rsa::settings("bvh:leaf=1"));
  REQUIRE(wide.nodes4().size() > 4);
  for (int i = 0; i < 64; ++i) {
    scene::ray r;
    r.origin = vec3(i * 3.0 - 0.5, 0, 0);
    r.dir = vec3(i % 2 ? 1 : -1, 0, 0);
    query_counts c;
    const auto h = wide.closest(r, c);
    INFO("ray " << i);
    CHECK(h.id == static_cast<std::uint32_t>(i));  // starts inside sphere i, leaves it first
    CHECK(c.tests == 1);
  }
}

namespace {

/// Entry and exit of the ray through box b (lo, hi) in double by division, unwidened, within
/// [0, inf): what an exact slab test would give, up to its own rounding.
bool reference_slabs(const scene::ray& r, const float lo[3], const float hi[3], double& tn) {
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (r.dir[a] == 0) {
      if (r.origin[a] < lo[a] || r.origin[a] > hi[a]) return false;
      continue;
    }
    double x = (lo[a] - r.origin[a]) / r.dir[a], y = (hi[a] - r.origin[a]) / r.dir[a];
    if (x > y) std::swap(x, y);
    t0 = std::max(t0, x);
    t1 = std::min(t1, y);
  }
  tn = t0;
  return t0 <= t1;
}

}  // namespace

TEST_CASE("bvh: the float slab test never loses a box the exact one meets", "[bvh]") {
  // Rays aimed at the corners, edges and faces of float boxes from origins that are not floats,
  // far from the coordinate origin compared with their distance to the box, so that rounding the
  // origin to the nearest float would shift a face by more than the widening covers.
  rsa_check::rng g(29);
  std::size_t hits = 0, lost = 0, late = 0, not_float = 0;
  for (const double offset : {0.0, 1000.0, 3e5, -7e6}) {
    for (int i = 0; i < 20000; ++i) {
      rsa::bvh4_node n;
      for (int k = 0; k < 4; ++k) {
        for (int a = 0; a < 3; ++a) {
          const float lo = static_cast<float>(offset + g.uniform(-4, 4));
          const float hi = static_cast<float>(lo + g.uniform(0, 2) * (g.uniform() < 0.2 ? 0 : 1));
          n.box[a][0][k] = lo;
          n.box[a][1][k] = std::max(lo, hi);
        }
        n.child[k] = n.count[k] = 0;
      }
      const int k = static_cast<int>(g.next() % 4);
      vec3 target;
      for (int a = 0; a < 3; ++a) {
        const double lo = n.box[a][0][k], hi = n.box[a][1][k];
        const double u = g.uniform();
        target[a] = u < 0.35 ? lo : (u < 0.7 ? hi : lo + (hi - lo) * g.uniform());
      }
      scene::ray r;
      r.origin = target + vec3(g.uniform(-3, 3), g.uniform(-3, 3), g.uniform(-3, 3));
      r.dir = target - r.origin;
      if (g.uniform() < 0.15) {  // a zero component: the origin in the target's plane
        const int a = static_cast<int>(g.next() % 3);
        r.dir[a] = 0;
        r.origin[a] = target[a];
      }
      if (g.uniform() < 0.5) r.dir = r.dir * g.uniform(0.01, 100);
      const rsa::wide_ray wr(r, true);
      not_float += !wr.use_float;
      float entry[4];
      const unsigned m = rsa::hit4_float(n, wr, rsa::wide_lower(0), rsa::wide_upper(r.tmax), entry);
      double de[4];
      const unsigned md = rsa::hit4_exact(n, wr, 0, r.tmax, de);
      for (int j = 0; j < 4; ++j) {
        float lo[3], hi[3];
        for (int a = 0; a < 3; ++a) {
          lo[a] = n.box[a][0][j];
          hi[a] = n.box[a][1][j];
        }
        double tn;
        if (!reference_slabs(r, lo, hi, tn)) continue;
        ++hits;
        lost += !(m >> j & 1u) || !(md >> j & 1u);
        late += (m >> j & 1u) && !(entry[j] <= tn);
      }
    }
  }
  INFO(hits << " boxes met, " << lost << " lost, " << late << " entered late");
  CHECK(not_float == 0);
  CHECK(hits > 40000);
  CHECK(lost == 0);
  CHECK(late == 0);
}

TEST_CASE("bvh: a ray with tmin < 0 takes the double slab test and meets boxes behind it",
          "[bvh]") {
  // The float test widens an entry by scaling the ray's reciprocals, which widens only an entry
  // that is not negative; a ray whose interval starts below zero must take the exact test.
  for (const double tmin : {0.0, 1e-9, -1e-9, -20.0, std::nan("")}) {
    scene::ray r;
    r.origin = vec3(0.5, 0.25, 0.125);
    r.dir = vec3(1, 0.1, -0.2);
    r.tmin = tmin;
    INFO("tmin " << tmin);
    CHECK(rsa::wide_ray(r, true).use_float == (tmin >= 0));
  }
  // Spheres on both sides of the rays' origins, tmin in [-100, 0]: the nearest hit often lies
  // behind the origin.
  scene::scene s;
  scene::builder bld(s);
  for (int i = -20; i <= 20; ++i)
    if (i != 0) bld.add(scene::sphere{vec3(i * 3.0, 0, 0), 1});
  const auto p = prepare(s);
  const rsa::bvh wide(p, rsa::settings("bvh:leaf=1"));
  REQUIRE(wide.nodes4().size() > 4);
  rsa_check::rng g(37);
  std::vector<scene::ray> rays;
  for (int i = 0; i < 400; ++i) {
    scene::ray r;
    r.origin = vec3(g.uniform(-30, 30), g.uniform(-0.5, 0.5), g.uniform(-0.5, 0.5));
    r.dir = vec3(g.uniform() < 0.5 ? -1 : 1, g.uniform(-0.01, 0.01), g.uniform(-0.01, 0.01));
    r.tmin = -g.uniform(0, 100);
    rays.push_back(r);
  }
  const auto res = rsa_check::check_against_naive(*p, wide, rays);
  INFO(res.summary());
  CHECK(res.ok());
  std::size_t behind = 0;
  for (const scene::ray& r : rays) {
    query_counts c;
    const auto h = wide.closest(r, c);
    behind += h.found() && h.hit.t < 0;
  }
  CHECK(behind > 100);
}

TEST_CASE("bvh: grazing hits on tight boxes far from the origin", "[bvh]") {
  // Small spheres whose boxes are exact floats near (1000, -2000, 500), and rays that enter each
  // one at a point where it touches its box, at shallow angles: the box is met only just, over
  // an interval far shorter than the origin's rounding to float would shift it.
  scene::scene s;
  scene::builder bld(s);
  const double ulp = 0x1p-13;  // of floats in [1024, 2048)
  const vec3 base(1100, -2000, 1500);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) bld.add(scene::sphere{base + vec3(i, j, 0) * (64 * ulp), ulp});
  const auto p = prepare(s);
  rsa_check::rng g(31);
  std::vector<scene::ray> rays;
  for (std::uint32_t id = 0; id < p->size(); ++id) {
    const vec3 c = 0.5 * (p->bounds(id).lo + p->bounds(id).hi);
    for (int a = 0; a < 3; ++a)
      for (const double side : {-1.0, 1.0}) {
        vec3 touch = c;
        touch[a] += side * ulp;
        for (int n = 0; n < 6; ++n) {
          vec3 d(g.uniform(-1, 1), g.uniform(-1, 1), g.uniform(-1, 1));
          d[a] = -side * g.uniform(0.002, 0.05);  // into the sphere, shallow
          scene::ray r;
          r.origin = touch - d * g.uniform(0.5, 2);
          r.dir = d;
          rays.push_back(r);
        }
      }
  }
  for (const char* spec : {"bvh:leaf=1", "bvh"}) {
    const rsa::bvh b(p, rsa::settings(spec));
    const auto res = rsa_check::check_against_naive(*p, b, rays);
    INFO(spec << ": " << res.summary());
    CHECK(res.ok());
    CHECK(res.hits > rays.size() / 2);
  }
}
