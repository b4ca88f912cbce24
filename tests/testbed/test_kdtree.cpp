// The kd-tree RSA (rsa/kdtree.hpp): answers equal to naive's on SPD scenes and on awkward rays
// (axis-parallel with ±0 components, rays in and across split planes), census identities,
// settings. A hidden test ([.kdtree-measure]) prints the figures of the SPD scenes at paper size.

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <rayprobe/probe/census.hpp>
#include <rayprobe/rsa/kdtree.hpp>
#include <rayprobe/rsa/naive.hpp>

#include "rsa_check.hpp"

using rayprobe::rsa::kdtree;
using rayprobe::rsa::settings;
using rayprobe::scene::aabb;
using rayprobe::scene::ray;
using rayprobe::scene::vec3;

namespace {

/// Rays parallel to one or two axes, with +0 and -0 components, from random origins.
std::vector<ray> axis_parallel_rays(const aabb& box, std::size_t n, std::uint64_t seed) {
  rsa_check::rng g(seed);
  const aabb b = rsa_check::grown(box, 0.05);
  std::vector<ray> rays;
  for (std::size_t i = 0; i < n; ++i) {
    ray r;
    r.origin = g.in_box(b);
    const int a = static_cast<int>(i % 3);
    vec3 d(i % 2 ? 0.0 : -0.0, (i / 2) % 2 ? 0.0 : -0.0, (i / 4) % 2 ? -0.0 : 0.0);
    d[a] = (i / 3) % 2 ? 1.0 : -1.0;
    if (i % 5 == 0) d[(a + 1) % 3] = (i / 7) % 2 ? 0.5 : -0.5;  // parallel to one axis only
    r.dir = d;
    if (i % 4 == 1) r.tmax = g.uniform(0.1, 1.0) * box.diagonal();
    rays.push_back(r);
  }
  return rays;
}

/// Rays in and across the tree's split planes: origins on a plane, directions within it (a ±0
/// component on its axis), across it, and axis-parallel inside it.
std::vector<ray> split_plane_rays(const kdtree& t, const aabb& box, std::size_t n,
                                  std::uint64_t seed) {
  rsa_check::rng g(seed);
  std::vector<ray> rays;
  const auto& nodes = t.nodes();
  std::vector<std::uint32_t> inner;
  for (std::uint32_t i = 0; i < nodes.size(); ++i)
    if (!nodes[i].leaf()) inner.push_back(i);
  if (inner.empty()) return rays;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& nd = nodes[inner[g.next() % inner.size()]];
    const int k = nd.axis();
    ray r;
    r.origin = g.in_box(box);
    r.origin[k] = nd.split;
    r.dir = g.direction();
    switch (i % 4) {
      case 0:
        r.dir[k] = 0.0;
        break;  // in the plane
      case 1:
        r.dir[k] = -0.0;
        break;  // in the plane
      case 2:
        break;  // across it, starting on it
      case 3:   // in the plane and parallel to a second axis
        r.dir[k] = 0.0;
        r.dir[(k + 1) % 3] = -0.0;
        break;
    }
    if (r.dir == vec3(0)) r.dir[(k + 2) % 3] = 1;
    // Start some outside the box, aimed back through the plane's interior.
    if (i % 3 == 2) {
      r.origin -= 2.0 * box.diagonal() * r.dir;
      r.origin[k] = nd.split;
      if (r.dir[k] != 0) r.origin[k] -= r.dir[k] * 2.0 * box.diagonal();
    }
    rays.push_back(r);
  }
  return rays;
}

void check_census(const kdtree& t, std::size_t n) {
  const rayprobe::census c = t.census();
  INFO(t.name() << ": NG " << c.NG << " NE " << c.NE << " NEE " << c.NEE << " NER " << c.NER);
  CHECK(c.NE == c.NG + 1);
  CHECK(c.NEE <= c.NE);
  CHECK(c.NER >= n);  // every object is in some leaf
  CHECK(c.NER == t.references().size());
  CHECK(t.nodes().size() == c.NG + c.NE);
  CHECK(t.depth() <= t.params().max_depth);
  // The same figures by the generic tree walk of census.hpp.
  const auto& nodes = t.nodes();
  const rayprobe::census w = rayprobe::census_of_tree(
      std::uint32_t{0}, [&](std::uint32_t i) { return nodes[i].leaf(); },
      [&](std::uint32_t i, auto push) {
        push(i + 1);
        push(nodes[i].right());
      },
      [&](std::uint32_t i) { return nodes[i].count(); });
  CHECK(w == c);
  // The depth the build reports is the deepest node's by a walk of the tree.
  int deepest = 0;
  std::vector<std::pair<std::uint32_t, int>> stack{{0u, 0}};
  while (!stack.empty()) {
    const auto [i, d] = stack.back();
    stack.pop_back();
    deepest = std::max(deepest, d);
    if (!nodes[i].leaf()) {
      stack.push_back({i + 1, d + 1});
      stack.push_back({nodes[i].right(), d + 1});
    }
  }
  CHECK(t.depth() == deepest);
  // Every object is referenced at least once.
  std::vector<char> seen(n, 0);
  for (std::uint32_t id : t.references()) {
    REQUIRE(id < n);
    seen[id] = 1;
  }
  std::size_t missing = 0;
  for (char s : seen) missing += s == 0;
  CHECK(missing == 0);
}

void check_scene(const std::string& name, int size, std::size_t nrays) {
  const auto tc = rsa_check::spd_case(name, size);
  const kdtree t(tc.prepared, settings("kdtree"), tc.source);
  INFO(name << ":" << size << " N=" << tc.prepared->size() << " " << t.name());
  check_census(t, tc.prepared->size());
  CHECK(t.census().NG > 0);

  std::vector<ray> rays = rsa_check::test_rays(tc, nrays, 1000 + size);
  const auto ap = axis_parallel_rays(tc.prepared->scene_bounds(), nrays / 2, 77);
  rays.insert(rays.end(), ap.begin(), ap.end());
  const auto sp = split_plane_rays(t, tc.prepared->scene_bounds(), nrays / 2, 99);
  rays.insert(rays.end(), sp.begin(), sp.end());
  const auto res = rsa_check::check_against_naive(*tc.prepared, t, rays);
  INFO(res.summary());
  CHECK(res.ok());
  CHECK(res.hits > 0);
  CHECK(res.closest.ties <= res.queries / 100);
  // The tree tests far fewer objects than naive's N per query.
  CHECK(res.tests < res.queries * tc.prepared->size());
}

}  // namespace

TEST_CASE("kdtree agrees with naive on SPD scenes", "[kdtree]") {
  check_scene("balls", 2, 300);
  check_scene("gears", 2, 200);
  check_scene("jacks", 2, 300);
  check_scene("lattice", 2, 300);
  check_scene("mount", 3, 300);
  check_scene("rings", 2, 200);
  check_scene("sombrero", 1, 150);
  check_scene("teapot", 2, 200);
  check_scene("tetra", 3, 300);
  check_scene("tree", 4, 300);
}

TEST_CASE("kdtree with box clipping and odd settings agrees with naive", "[kdtree]") {
  const auto tc = rsa_check::spd_case("gears", 1);
  const auto rays = rsa_check::test_rays(tc, 300, 5);
  for (const char* spec :
       {"kdtree:clip=box", "kdtree:eb=1", "kdtree:ct=0.1,ci=10", "kdtree:ct=5,ci=1",
        "kdtree:depth=3", "kdtree:depth=60,eb=0.1", "kdtree:mb=1", "kdtree:mb=1,clip=box,ci=3"}) {
    const kdtree t(tc.prepared, settings(spec), tc.source);
    INFO(spec << " -> " << t.name());
    check_census(t, tc.prepared->size());
    const auto res = rsa_check::check_against_naive(*tc.prepared, t, rays);
    INFO(res.summary());
    CHECK(res.ok());
  }
}

TEST_CASE("kdtree with binned planes and each clipping agrees with naive", "[kdtree]") {
  // The SPD scenes here are smaller than the default bin=1024, so only these settings bin; each
  // clipping on the scenes with spheres and cones (balls, jacks, rings, tree) and with polygons.
  for (const auto& [name, size] : std::vector<std::pair<std::string, int>>{
           {"balls", 3}, {"jacks", 2}, {"rings", 2}, {"tree", 5}, {"teapot", 2}, {"gears", 2}}) {
    const auto tc = rsa_check::spd_case(name, size);
    std::vector<ray> rays = rsa_check::test_rays(tc, 300, 31);
    const auto ap = axis_parallel_rays(tc.prepared->scene_bounds(), 100, 32);
    rays.insert(rays.end(), ap.begin(), ap.end());
    const kdtree exact(tc.prepared, settings("kdtree:bin=1000000000"), tc.source);
    for (const char* spec : {"kdtree:bin=0", "kdtree:bin=16,mb=1", "kdtree:bin=64,clip=box",
                             "kdtree:clip=polygons", "kdtree:clip=perfect,mb=0"}) {
      const kdtree t(tc.prepared, settings(spec), tc.source);
      INFO(name << ":" << size << " " << spec << " -> " << t.name());
      check_census(t, tc.prepared->size());
      std::vector<ray> all = rays;
      const auto sp = split_plane_rays(t, tc.prepared->scene_bounds(), 200, 33);
      all.insert(all.end(), sp.begin(), sp.end());
      const auto res = rsa_check::check_against_naive(*tc.prepared, t, all);
      INFO(res.summary());
      CHECK(res.ok());
      CHECK(res.hits > 0);
    }
    // bin=0 bins every node that has objects, so its planes are other than the exact sweep's.
    const kdtree binned(tc.prepared, settings("kdtree:bin=0"), tc.source);
    bool same = binned.nodes().size() == exact.nodes().size();
    for (std::size_t i = 0; same && i < exact.nodes().size(); ++i)
      same = binned.nodes()[i].split == exact.nodes()[i].split &&
             binned.nodes()[i].word == exact.nodes()[i].word;
    CHECK_FALSE(same);
  }
}

namespace {

/// Whether two builds made the same tree: every node (a leaf's `first` too) and reference.
bool same_tree(const rayprobe::rsa::detail::kd_nodes& a, const rayprobe::rsa::detail::kd_ids& ra,
               const rayprobe::rsa::detail::kd_nodes& b, const rayprobe::rsa::detail::kd_ids& rb) {
  if (a.size() != b.size() || ra != rb) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].split != b[i].split || a[i].word != b[i].word ||
        (a[i].leaf() && a[i].first != b[i].first))
      return false;
  return true;
}

}  // namespace

TEST_CASE("kdtree builds the same tree on several threads", "[kdtree][threads]") {
  using rayprobe::rsa::detail::kd_builder;
  // Binning every node of more than 16 objects and sharing out from the first object on, so
  // that these small scenes have binned levels, face splits (gears, teapot) and dozens of
  // subtrees to share, and the binned levels' passes over a node of 16 objects or more shared
  // out in chunks of 8; three threads for two cores, so that the tasks finish out of order.
  for (const auto& [name, size] : std::vector<std::pair<std::string, int>>{{"balls", 3},
                                                                          {"gears", 2},
                                                                          {"jacks", 2},
                                                                          {"lattice", 3},
                                                                          {"mount", 3},
                                                                          {"rings", 3},
                                                                          {"sombrero", 1},
                                                                          {"teapot", 4},
                                                                          {"tetra", 4},
                                                                          {"tree", 6}}) {
    const auto tc = rsa_check::spd_case(name, size);
    const kdtree ref(tc.prepared, settings("kdtree:threads=1"), tc.source);
    auto p = ref.params();
    p.bin_above = 16;
    p.parallel_above = 0;
    p.chunk = 8;
    const auto verts = rayprobe::rsa::detail::kd_vertices_of_source(tc.source);
    const auto shapes = [&tc](std::uint32_t id) { return &tc.source.objects[id].geometry; };
    rayprobe::rsa::detail::kd_nodes n1, n3;
    rayprobe::rsa::detail::kd_ids r1, r3;
    kd_builder b1(*tc.prepared, p, verts, shapes), b3(*tc.prepared, p, verts, shapes);
    b1.run(n1, r1, 1);
    b3.run(n3, r3, 3);
    INFO(name << ":" << size << ": " << n1.size() << " and " << n3.size() << " nodes");
    CHECK(n1.size() > 100);
    CHECK(same_tree(n1, r1, n3, r3));
    CHECK(b3.depth() == b1.depth());  // the deepest leaf of every thread's subtrees
    // And the build of bin=16 is not the default's: the binned levels were there to share.
    CHECK_FALSE(same_tree(n1, r1, ref.nodes(), ref.references()));
  }
  // Through the setting, on a scene above the parallel build's threshold (66,430 objects): the
  // name has the threads only when they are given.
  const auto big = rsa_check::spd_case("balls", 5);
  REQUIRE(big.prepared->size() > rayprobe::rsa::detail::kd_params{}.parallel_above);
  const kdtree one(big.prepared, settings("kdtree:threads=1"), big.source);
  const kdtree two(big.prepared, settings("kdtree:threads=2"), big.source);
  CHECK(same_tree(one.nodes(), one.references(), two.nodes(), two.references()));
  check_census(one, big.prepared->size());
  check_census(two, big.prepared->size());
  CHECK(two.name() == "kdtree:ci=1,ct=1,eb=0.9,depth=29,clip=perfect,mb=1,bin=1024,faces=1,threads=2");
  CHECK_THROWS_AS(kdtree(big.prepared, settings("kdtree:threads=-1"), big.source),
                  rayprobe::parse_error);
}

TEST_CASE("kdtree's radix sort of an axis's events orders them as the sweep needs", "[kdtree]") {
  using rayprobe::rsa::detail::kd_before_on_axis;
  using rayprobe::rsa::detail::kd_event;
  rsa_check::rng g(77);
  rayprobe::rsa::detail::kd_events tmp;
  for (const std::size_t m : {std::size_t{255}, std::size_t{256}, std::size_t{2049}}) {
    // Positions of both signs, ±0, many equal (a few dozen values) and some spread wide, each
    // with any type; the object ids number the events so that a lost or doubled one shows.
    std::vector<kd_event> e;
    for (std::size_t i = 0; i < m; ++i) {
      double pos = std::floor(g.uniform(-20.0, 20.0)) * 0.25;
      if (i % 7 == 0) pos = g.uniform(-1e6, 1e6);
      if (i % 11 == 0) pos = i % 2 ? 0.0 : -0.0;
      e.push_back({pos, static_cast<std::uint32_t>(i), 0, static_cast<std::uint8_t>(i * 7 % 3)});
    }
    std::vector<kd_event> sorted = e;
    rayprobe::rsa::detail::kd_sort_axis(sorted.data(), sorted.data() + sorted.size(), tmp);
    INFO(m << " events");
    bool ordered = true;
    for (std::size_t i = 1; i < m; ++i) ordered = ordered && !kd_before_on_axis(sorted[i], sorted[i - 1]);
    CHECK(ordered);
    std::vector<bool> seen(m, false);
    for (const kd_event& x : sorted) {
      REQUIRE(x.obj < m);
      CHECK_FALSE(seen[x.obj]);
      seen[x.obj] = true;
      CHECK(x.pos == e[x.obj].pos);
      CHECK(std::signbit(x.pos) == std::signbit(e[x.obj].pos));
      CHECK(x.type == e[x.obj].type);
    }
  }
}

TEST_CASE("kdtree's build lists: the large ones aligned for huge pages", "[kdtree]") {
  using rayprobe::rsa::detail::build_allocator;
  using rayprobe::rsa::detail::build_huge_page;
  build_allocator<double> a;
  for (const std::size_t n : {std::size_t{1}, std::size_t{1000}, build_huge_page / sizeof(double),
                              3 * build_huge_page / sizeof(double) + 5}) {
    INFO(n << " doubles");
    double* p = a.allocate(n);
    REQUIRE(p != nullptr);
    CHECK(reinterpret_cast<std::uintptr_t>(p) % alignof(double) == 0);
#if defined(__linux__)
    if (n * sizeof(double) >= build_huge_page)
      CHECK(reinterpret_cast<std::uintptr_t>(p) % build_huge_page == 0);
#endif
    for (std::size_t i = 0; i < n; ++i) p[i] = double(i);  // all of it is writable
    CHECK(p[n - 1] == double(n - 1));
    a.deallocate(p, n);
  }
  // As a vector's allocator, growing across the threshold and back.
  std::vector<int, build_allocator<int>> v;
  for (int i = 0; i < (1 << 20); ++i) v.push_back(i);
  CHECK(v[12345] == 12345);
  v.resize(10);
  v.shrink_to_fit();
  CHECK(v.back() == 9);
}

TEST_CASE("kdtree clips spheres and cones to the node", "[kdtree]") {
  using rayprobe::rsa::detail::kd_ball_extent;
  // The unit ball's part in x, y >= 0.5: |z| <= sqrt(1 - 0.5) there, and x, y <= sqrt(1 - 0.25).
  const aabb b{vec3(0.5, 0.5, -2), vec3(2, 2, 2)};
  const aabb e = kd_ball_extent(vec3(0), 1.0, b);
  REQUIRE_FALSE(e.empty());
  CHECK(e.lo.x == 0.5);
  CHECK(e.lo.y == 0.5);
  CHECK(e.hi.x == Approx(std::sqrt(0.75)).epsilon(1e-12));
  CHECK(e.hi.x >= std::sqrt(0.75));  // rounded outwards
  CHECK(e.lo.z == Approx(-std::sqrt(0.5)).epsilon(1e-12));
  CHECK(e.hi.z == Approx(std::sqrt(0.5)).epsilon(1e-12));
  CHECK(e.hi.z >= std::sqrt(0.5));
  // A box beyond the ball in its corner region: nothing of the ball inside.
  CHECK(kd_ball_extent(vec3(0), 1.0, aabb{vec3(0.6, 0.6, 0.6), vec3(2, 2, 2)}).empty());
  // Points of the sphere in the box are inside the extent.
  rsa_check::rng g(5);
  for (int i = 0; i < 2000; ++i) {
    const vec3 p = g.direction();
    if (!b.contains(p)) continue;
    INFO(p.x << " " << p.y << " " << p.z);
    CHECK(e.contains(p));
  }
  // On balls the clipped spheres make fewer references than their boxes cut by the node would.
  const auto tc = rsa_check::spd_case("balls", 3);
  const kdtree clipped(tc.prepared, settings("kdtree:clip=perfect"), tc.source);
  const kdtree boxed(tc.prepared, settings("kdtree:clip=polygons"), tc.source);
  CHECK(clipped.census().NER < boxed.census().NER);
  // A slanted cone in small boxes along it: every point of its surface inside a box is inside
  // the extent, and the extent is smaller than the cone's box cut by the node.
  using rayprobe::rsa::detail::kd_cone_extent;
  const rayprobe::scene::cone cn{vec3(-1, -0.8, -0.6), 0.2, vec3(1, 0.9, 0.7), 0.05};
  const aabb cb = rayprobe::scene::bounds(rayprobe::scene::shape{cn});
  const vec3 axis = cn.apex - cn.base;
  vec3 u = glm::normalize(glm::cross(axis, vec3(0, 0, 1)));
  vec3 v = glm::normalize(glm::cross(axis, u));
  int inside = 0, tighter = 0;
  for (int i = 0; i < 40; ++i) {
    // Slabs across the axis, of a tenth of its length, alternately in z and in x.
    const vec3 size = i % 2 ? vec3(1, 1, 0.13) : vec3(0.2, 1, 1);
    const vec3 lo =
        cn.base + g.uniform() * axis - size * vec3(g.uniform(), g.uniform(), g.uniform());
    const aabb node{lo, lo + size};
    const aabb ce = kd_cone_extent(cn, cb, node, 1e-12);
    const aabb cut = rayprobe::scene::intersection(cb, node);
    if (!ce.empty()) {
      const vec3 e = ce.hi - ce.lo, f = cut.hi - cut.lo;
      tighter += e.x * e.y * e.z < 0.99 * f.x * f.y * f.z;
      CHECK(cut.contains(ce.lo));
      CHECK(cut.contains(ce.hi));
    }
    for (int j = 0; j < 4000; ++j) {
      const double t = g.uniform(), a = g.uniform(0, 6.283185307179586);
      const double r = cn.base_radius + t * (cn.apex_radius - cn.base_radius);
      const vec3 q = cn.base + t * axis + r * (std::cos(a) * u + std::sin(a) * v);
      if (!node.contains(q)) continue;
      ++inside;
      INFO("box " << i << " point " << q.x << " " << q.y << " " << q.z);
      REQUIRE_FALSE(ce.empty());
      CHECK(ce.contains(q));
    }
  }
  CHECK(inside > 1000);
  CHECK(tighter > 5);
  // On rings (slanted cylinders) the clipped cones make fewer references than their boxes.
  const auto rc = rsa_check::spd_case("rings", 2);
  const kdtree rclipped(rc.prepared, settings("kdtree:clip=perfect"), rc.source);
  const kdtree rboxed(rc.prepared, settings("kdtree:clip=polygons"), rc.source);
  CHECK(rclipped.census().NER < rboxed.census().NER);
}

TEST_CASE("kdtree: a ray through the corner of two split planes keeps the cell behind it",
          "[kdtree]") {
  // From the adversarial rays: a ray in the plane z = 1 through a gear face's corner vertex,
  // which is also the corner of two perfect splits (x and y). The cell holding the face is met at
  // one t, where an x-plane's tplane is compared with an interval end set by a y-plane; the y
  // plane's rounding (its slack, ~1e-13 here) exceeds the x plane's own (~1e-15), and the cell was
  // skipped. Each interval end now carries the slack of the plane that set it.
  const auto tc = rsa_check::spd_case("gears", 2);
  const kdtree kd(tc.prepared, settings("kdtree"), tc.source);
  const rayprobe::rsa::naive oracle(tc.prepared);
  const ray r{{-0x1.333701f28dfe4p-6, 0x1.5063fd69b4a75p-1, 0x1p+0},
              {0x1.6575e5a8bf3c8p-5, -0x1.8265d945b29p-6, 0x0p+0},
              0,
              rayprobe::scene::infinity};
  rayprobe::no_counts nc;
  const auto want = oracle.closest(r, nc);
  REQUIRE(want.found());
  CHECK(want.id == 504);
  const auto got = kd.closest(r, nc);
  CHECK(got.id == want.id);
  CHECK(got.hit.t == want.hit.t);
  CHECK(kd.occluded(r, nc) != rayprobe::rsa::no_object);
}

TEST_CASE("kdtree with a mailbox answers alike with fewer tests", "[kdtree]") {
  for (const char* name : {"balls", "teapot"}) {
    const auto tc = rsa_check::spd_case(name, 2);
    const kdtree plain(tc.prepared, settings("kdtree:mb=0"), tc.source);
    const kdtree mail(tc.prepared, settings("kdtree:mb=1"), tc.source);
    CHECK(mail.census() == plain.census());
    const auto rays = rsa_check::test_rays(tc, 300, 21);
    std::uint64_t tests_plain = 0, tests_mail = 0;
    std::size_t differ = 0;
    for (const ray& r : rays) {
      rayprobe::query_counts a, b;
      const auto ha = plain.closest(r, a);
      const auto hb = mail.closest(r, b);
      differ += ha.id != hb.id || (ha.found() && ha.hit.t != hb.hit.t);
      differ += plain.occluded(r, a) != mail.occluded(r, b);
      CHECK(a.steps == b.steps);  // the same nodes are entered
      tests_plain += a.tests;
      tests_mail += b.tests;
    }
    INFO(name << ": " << tests_plain << " tests without, " << tests_mail << " with the mailbox");
    CHECK(differ == 0);
    CHECK(tests_mail < tests_plain);
  }
}

TEST_CASE("kdtree settings and names", "[kdtree]") {
  const auto tc = rsa_check::spd_case("tetra", 2);
  const kdtree d(tc.prepared, settings("kdtree"), tc.source);
  CHECK(d.name() == "kdtree:ci=1,ct=1,eb=0.9,depth=13,clip=perfect,mb=1,bin=1024,faces=1");
  const kdtree b(tc.prepared, settings("kdtree:ci=2,depth=5,clip=box"), tc.source);
  CHECK(b.name() == "kdtree:ci=2,ct=1,eb=0.9,depth=5,clip=box,mb=1,bin=1024,faces=1");
  CHECK(b.depth() <= 5);
  // Without the source scene's vertices there is no perfect clipping, unless prepared_scene
  // provides the vertices itself.
  const kdtree p(tc.prepared);
  if constexpr (!rayprobe::rsa::detail::kd_has_vertices<rayprobe::scene::prepared_scene>::value) {
    CHECK(p.name() == "kdtree:ci=1,ct=1,eb=0.9,depth=13,clip=box,mb=1,bin=1024,faces=1");
    CHECK_THROWS_AS(kdtree(tc.prepared, settings("kdtree:clip=perfect")), rayprobe::parse_error);
    CHECK_THROWS_AS(kdtree(tc.prepared, settings("kdtree:clip=polygons")), rayprobe::parse_error);
  }
  CHECK_THROWS_AS(kdtree(tc.prepared, settings("kdtree:bogus=1")), rayprobe::parse_error);
  CHECK_THROWS_AS(kdtree(tc.prepared, settings("kdtree:eb=1.5")), rayprobe::parse_error);
  CHECK_THROWS_AS(kdtree(tc.prepared, settings("kdtree:depth=61")), rayprobe::parse_error);
  CHECK_THROWS_AS(kdtree(tc.prepared, settings("kdtree:bin=-1")), rayprobe::parse_error);
  CHECK_THROWS_AS(kdtree(tc.prepared, settings("kdtree:mb=2")), rayprobe::parse_error);
  CHECK_THROWS_AS(kdtree(tc.prepared, settings("kdtree:ci=0")), rayprobe::parse_error);
  CHECK_THROWS_AS(kdtree(nullptr), rayprobe::usage_error);
  rayprobe::scene::scene other = tc.source;
  other.objects.pop_back();
  CHECK_THROWS_AS(kdtree(tc.prepared, settings("kdtree"), other), rayprobe::usage_error);
  // depth=0: one leaf holding every object.
  const kdtree one(tc.prepared, settings("kdtree:depth=0"), tc.source);
  CHECK(one.census().NG == 0);
  CHECK(one.census().NE == 1);
  CHECK(one.census().NER == tc.prepared->size());
}

TEST_CASE("kdtree on tiny and degenerate scenes", "[kdtree]") {
  using namespace rayprobe::scene;
  SECTION("empty scene: one empty leaf, every ray misses") {
    scene s;
    auto p = std::make_shared<const prepared_scene>(s);
    const kdtree t(p, settings("kdtree"), s);
    CHECK(t.census().NE == 1);
    CHECK(t.census().NEE == 1);
    rayprobe::query_counts c;
    ray r;
    CHECK_FALSE(t.closest(r, c).found());
    CHECK(t.occluded(r, c) == rayprobe::rsa::no_object);
    CHECK(c.steps == 0);
  }
  SECTION("coplanar polygons in a flat scene, rays in and across the plane") {
    scene s;
    builder b(s);
    for (int i = 0; i < 40; ++i)
      for (int j = 0; j < 2; ++j) {
        const double x = i * 0.5, y = j * 0.5;
        b.add(polygon{{vec3(x, y, 0), vec3(x + 0.5, y, 0), vec3(x + 0.5, y + 0.5, 0)}});
        b.add(polygon{{vec3(x, y, 0), vec3(x + 0.5, y + 0.5, 0), vec3(x, y + 0.5, 0)}});
      }
    for (int i = 0; i < 20; ++i) b.add(sphere{vec3(i, 0.5, 0.3 * (i % 3)), 0.2});
    auto p = std::make_shared<const prepared_scene>(s);
    const kdtree t(p, settings("kdtree"), s);
    check_census(t, p->size());
    CHECK(t.census().NG > 0);
    std::vector<ray> rays = rsa_check::random_rays(p->scene_bounds(), 400, 3);
    const auto ap = axis_parallel_rays(p->scene_bounds(), 400, 4);
    rays.insert(rays.end(), ap.begin(), ap.end());
    const auto sp = split_plane_rays(t, p->scene_bounds(), 400, 5);
    rays.insert(rays.end(), sp.begin(), sp.end());
    // Rays in the polygons' plane z = 0 along x and y, and rays through shared vertices.
    for (int i = 0; i < 40; ++i) {
      ray r;
      r.origin = vec3(-1, 0.25 * (i % 5), 0);
      r.dir = vec3(1, i % 2 ? 0.0 : -0.0, i % 3 ? 0.0 : -0.0);
      rays.push_back(r);
      r.origin = vec3(0.5 * i, 0.5, 1);
      r.dir = vec3(-0.0, 0.0, -1);
      rays.push_back(r);
    }
    const auto res = rsa_check::check_against_naive(*p, t, rays);
    INFO(res.summary());
    CHECK(res.ok());
    CHECK(res.hits > 100);
  }
}

TEST_CASE("kdtree puts flat objects on a face of the scene box into flat children", "[kdtree]") {
  using namespace rayprobe::scene;
  // A floor of 16 x 16 squares on the box's bottom face z = 0, a ceiling of 4 x 4 on its top
  // face z = 4, balls between them: the squares belong in flat cells of their faces only, not
  // in every cell above the floor or below the ceiling.
  scene s;
  builder b(s);
  for (int i = 0; i < 16; ++i)
    for (int j = 0; j < 16; ++j) {
      const double x = i * 0.5 - 4, y = j * 0.5 - 4;
      b.add(polygon{
          {vec3(x, y, 0), vec3(x + 0.5, y, 0), vec3(x + 0.5, y + 0.5, 0), vec3(x, y + 0.5, 0)}});
    }
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const double x = i * 2.0 - 4, y = j * 2.0 - 4;
      b.add(polygon{{vec3(x, y, 4), vec3(x, y + 2, 4), vec3(x + 2, y + 2, 4), vec3(x + 2, y, 4)}});
    }
  const std::uint32_t squares = 16 * 16 + 4 * 4;
  rsa_check::rng g(17);
  for (int i = 0; i < 300; ++i) {
    const vec3 c(g.uniform(-3.5, 3.5), g.uniform(-3.5, 3.5), g.uniform(1, 3));
    b.add(sphere{c, 0.15});
  }
  auto p = std::make_shared<const prepared_scene>(s);
  // Rays between the faces, never reaching either, and random ones.
  std::vector<ray> level;
  for (int i = 0; i < 400; ++i) {
    ray r;
    r.origin = vec3(g.uniform(-4, 4), g.uniform(-4, 4), g.uniform(0.5, 3.5));
    const double a = g.uniform(0, 6.283185307179586);
    r.dir = vec3(std::cos(a), std::sin(a), g.uniform(-0.05, 0.05));
    r.tmax = 8;
    level.push_back(r);
  }
  std::vector<ray> rays = rsa_check::random_rays(p->scene_bounds(), 400, 21);
  const auto ap = axis_parallel_rays(p->scene_bounds(), 300, 22);
  rays.insert(rays.end(), ap.begin(), ap.end());
  rays.insert(rays.end(), level.begin(), level.end());
  // The exact sweep throughout, and binned planes above 64 objects (the face planes of both).
  for (const char* spec :
       {"kdtree:bin=1000000000", "kdtree:bin=64", "kdtree:bin=64,mb=0", "kdtree:faces=0"}) {
    const kdtree t(p, settings(spec), s);
    const bool faces = t.params().faces;
    INFO(t.name());
    check_census(t, p->size());
    const auto res = rsa_check::check_against_naive(*p, t, rays);
    INFO(res.summary());
    CHECK(res.ok());
    CHECK(res.hits > 100);
    // Every reference to a square is in a leaf flat on z, the square's face: walked from the
    // scene box down through the split planes.
    std::size_t square_refs = 0, in_flat = 0;
    std::vector<std::pair<std::uint32_t, aabb>> stack{{0u, p->scene_bounds()}};
    while (!stack.empty()) {
      const auto [i, box] = stack.back();
      stack.pop_back();
      const auto& nd = t.nodes()[i];
      if (!nd.leaf()) {
        aabb l = box, r = box;
        l.hi[nd.axis()] = nd.split;
        r.lo[nd.axis()] = nd.split;
        stack.push_back({i + 1, l});
        stack.push_back({nd.right(), r});
        continue;
      }
      for (std::uint32_t j = 0; j < nd.count(); ++j)
        if (t.references()[nd.first + j] < squares) {
          ++square_refs;
          in_flat += box.lo.z == box.hi.z;
        }
    }
    CHECK(square_refs >= squares);
    if (!faces)  // without face planes the squares sit in the cells above and below the faces
      CHECK(in_flat < square_refs / 2);
    else if (t.params().bin_above < p->size())  // the binned root takes the face planes first
      CHECK(in_flat == square_refs);
    else  // the exact sweep takes them where they pay: all but the squares under a ball or two
      CHECK(in_flat * 10 >= square_refs * 9);
  }
}

TEST_CASE("kdtree counts steps per node entered and no tests in empty leaves", "[kdtree]") {
  const auto tc = rsa_check::spd_case("balls", 3);
  const kdtree t(tc.prepared, settings("kdtree"), tc.source);
  REQUIRE(t.census().NEE > 0);
  const auto rays = rsa_check::random_rays(tc.prepared->scene_bounds(), 500, 11);
  std::uint64_t steps = 0, leaves = 0, empty = 0;
  for (const ray& r : rays) {
    rayprobe::query_counts c;
    const auto h = t.closest(r, c);
    // A ray that enters the scene box enters the root; a hit needs a leaf.
    if (h.found()) CHECK(c.elementary_steps > 0);
    CHECK(c.tests >= c.successes);
    steps += c.steps;
    leaves += c.elementary_steps;
    empty += c.empty_steps;
  }
  CHECK(steps > leaves);
  CHECK(leaves > empty);
  CHECK(empty > 0);  // empty leaves are entered and counted
  // A built RSA: counted and timed shooters agree.
  auto shared = std::make_shared<const kdtree>(tc.prepared, settings("kdtree"), tc.source);
  const auto built = rayprobe::rsa::make_built(shared, 0.0);
  CHECK(built.census == shared->census());
  CHECK(built.name == shared->name());
  const auto res = rsa_check::check_against_naive(*tc.prepared, built, rays);
  INFO(res.summary());
  CHECK(res.ok());
}

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// This thread's CPU time in seconds (less disturbed by other processes than wall time).
double thread_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

/// Figures of one kind of query: counted, then timed against the replay of its answers (one test
/// per query that hit, the ideal RSA's work).
struct run_figures {
  std::size_t queries = 0, hits = 0;
  std::uint64_t tests = 0, steps = 0, leaves = 0, empty = 0;
  double t_rsa = 0, t_min = 0;
};

run_figures measure_rays(const kdtree& t, const std::vector<ray>& rays, bool any, int repeats) {
  run_figures f;
  const auto& s = t.scene();
  std::vector<std::uint32_t> answer(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) {
    rayprobe::query_counts c;
    answer[i] = any ? t.occluded(rays[i], c) : t.closest(rays[i], c).id;
    f.hits += answer[i] != rayprobe::rsa::no_object;
    f.tests += c.tests;
    f.steps += c.steps;
    f.leaves += c.elementary_steps;
    f.empty += c.empty_steps;
  }
  f.queries = rays.size();
  double best_rsa = 1e300, best_min = 1e300;
  std::uint64_t sink = 0;
  for (int rep = 0; rep < repeats; ++rep) {
    double t0 = thread_seconds();
    for (const ray& r : rays) {
      rayprobe::no_counts c;
      sink += any ? t.occluded(r, c) : t.closest(r, c).id;
    }
    best_rsa = std::min(best_rsa, thread_seconds() - t0);
    t0 = thread_seconds();
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const std::uint32_t id = answer[i];
      if (id == rayprobe::rsa::no_object) continue;
      if (any) {
        sink += s.occludes(id, rays[i]);
      } else {
        rayprobe::scene::hit h;
        sink += s.intersect(id, rays[i], h);
      }
    }
    best_min = std::min(best_min, thread_seconds() - t0);
  }
  f.t_rsa = best_rsa;
  f.t_min = best_min;
  if (sink == 42) std::printf(" ");
  return f;
}

}  // namespace

// Run in Release: testbed_tests "[.kdtree-measure]" (RAYPROBE_KD_SPEC picks the settings,
// RAYPROBE_KD_SCENES a comma-separated list, RAYPROBE_KD_VIEW the view rays per side,
// RAYPROBE_KD_REPEATS the timed repetitions, of which the least thread CPU time is kept).
// YRUN here is the kd-tree's time over the replay's (one test per query that hit), for the view
// rays and their shadow rays — the SPD tracer's queries without reflections.
TEST_CASE("kdtree figures on the SPD scenes at paper size", "[.kdtree-measure]") {
  const char* spec_env = std::getenv("RAYPROBE_KD_SPEC");
  const std::string spec = spec_env ? spec_env : "kdtree";
  const char* scenes_env = std::getenv("RAYPROBE_KD_SCENES");
  const char* side_env = std::getenv("RAYPROBE_KD_VIEW");
  const int side = side_env ? std::atoi(side_env) : 513;
  std::vector<std::string> names;
  if (scenes_env) {
    std::string s = scenes_env, cur;
    for (char ch : s + ",")
      if (ch == ',') {
        if (!cur.empty()) names.push_back(cur);
        cur.clear();
      } else {
        cur += ch;
      }
  } else {
    for (const auto& e : rayprobe::scene::spd::catalogue()) names.push_back(e.name);
  }
  std::printf("%-9s %6s %8s %6s %6s %6s %7s | %6s %6s %6s %6s | %6s %6s %6s | %6s %6s %6s | %7s\n",
              "scene", "N", "TB[s]", "NG", "NEE", "NER/N", "depth", "rITMv", "NTSv", "NETSv",
              "YRUNv", "rITMs", "NTSs", "YRUNs", "rITMr", "NTSr", "YRUNr", "Mray/s");
  double sum_yrun = 0;
  for (const std::string& name : names) {
    int size = 0;
    for (const auto& e : rayprobe::scene::spd::catalogue())
      if (name == e.name) size = e.paper_size;
    const auto tc = rsa_check::spd_case(name, size);
    const auto t0 = std::chrono::steady_clock::now();
    const kdtree t(tc.prepared, settings(spec), tc.source);
    const double tb = seconds_since(t0);
    const auto view = rsa_check::view_rays(tc.source.camera, side);
    // Shadow rays of the view hits, found by the tree (as rsa_check::shadow_rays does by naive).
    std::vector<ray> shadow;
    const double eps = 1e-6 * tc.prepared->scene_bounds().diagonal();
    for (const ray& r : view) {
      rayprobe::no_counts c;
      const auto h = t.closest(r, c);
      if (!h.found()) continue;
      const vec3 p = r.at(h.hit.t);
      for (const auto& l : tc.source.lights) {
        const vec3 n = h.hit.geometric_normal;
        ray q;
        q.origin = p + (glm::dot(n, l.position - p) >= 0 ? eps : -eps) * n;
        q.dir = l.position - q.origin;
        q.tmax = 1;
        shadow.push_back(q);
      }
    }
    const auto random = rsa_check::random_rays(tc.prepared->scene_bounds(), 100000, 17);
    const char* rep_env = std::getenv("RAYPROBE_KD_REPEATS");
    const int reps = rep_env ? std::max(1, std::atoi(rep_env)) : 5;
    const run_figures v = measure_rays(t, view, false, reps);
    const run_figures sh = measure_rays(t, shadow, true, reps);
    const run_figures rr = measure_rays(t, random, false, reps);
    auto ritm = [](const run_figures& f) { return f.hits ? double(f.tests) / f.hits : -1.0; };
    auto nts = [](const run_figures& f) { return double(f.steps) / f.queries; };
    auto yrun = [](const run_figures& f) { return f.t_min > 0 ? f.t_rsa / f.t_min : -1.0; };
    run_figures tp = v;  // view + shadow: the SPD tracer's mix without reflections
    tp.t_rsa += sh.t_rsa;
    tp.t_min += sh.t_min;
    const double y = yrun(tp);
    sum_yrun += y;
    const auto c = t.census();
    std::printf(
        "%-9s %6zu %8.3f %6llu %6llu %6.2f %7d | %6.2f %6.1f %6.2f %6.2f | %6.2f %6.1f %6.2f | "
        "%6.2f %6.1f %6.2f | %7.2f\n",
        name.c_str(), tc.prepared->size(), tb, (unsigned long long)c.NG, (unsigned long long)c.NEE,
        double(c.NER) / tc.prepared->size(), t.depth(), ritm(v), nts(v),
        double(v.leaves) / v.queries, y, ritm(sh), nts(sh), yrun(sh), ritm(rr), nts(rr), yrun(rr),
        (v.queries + sh.queries) / (v.t_rsa + sh.t_rsa) * 1e-6);
    if (std::getenv("RAYPROBE_KD_VERBOSE"))
      std::printf(
          "  view: %.0f ns/query, %.0f ns/replayed test, rSI %.3f; shadow: %.0f ns/query, "
          "%.0f ns/replayed test, rSI %.3f\n",
          v.t_rsa / v.queries * 1e9, v.t_min / std::max<std::size_t>(v.hits, 1) * 1e9,
          double(v.hits) / v.queries, sh.t_rsa / sh.queries * 1e9,
          sh.t_min / std::max<std::size_t>(sh.hits, 1) * 1e9, double(sh.hits) / sh.queries);
    std::fflush(stdout);
    CHECK(c.NE == c.NG + 1);
  }
  std::printf("%s: average YRUN (view + shadow rays) over %zu scenes: %.2f\n", spec.c_str(),
              names.size(), sum_yrun / names.size());
}

TEST_CASE("kdtree build time over size factors", "[.kdtree-measure-build]") {
  std::printf("%-9s %4s %8s %9s %12s\n", "scene", "size", "N", "TB[s]", "TB/(NlogN)[ns]");
  for (const auto& [name, sizes] :
       std::vector<std::pair<std::string, std::vector<int>>>{{"tetra", {5, 6, 7, 8}},
                                                             {"sombrero", {1, 2, 3, 4}},
                                                             {"balls", {2, 3, 4, 5}},
                                                             {"gears", {2, 4, 6, 8}},
                                                             {"teapot", {6, 12, 24, 48}}}) {
    // The build is O(N log N): over each scene's sizes (N grows 64 times or more) TB grows as
    // N^1.0 to N^1.35 here (log N and the caches add to the exponent 1); a build quadratic in N
    // grows as N^2. The exponent, a least-squares fit of log TB against log N, must stay below
    // 1.5.
    std::vector<double> xs, ys;
    for (int size : sizes) {
      const auto tc = rsa_check::spd_case(name, size);
      double best = 1e300;
      for (int rep = 0; rep < 2; ++rep) {
        const auto t0 = std::chrono::steady_clock::now();
        const kdtree t(tc.prepared, settings("kdtree"), tc.source);
        best = std::min(best, seconds_since(t0));
      }
      const double n = double(tc.prepared->size());
      std::printf("%-9s %4d %8.0f %9.4f %12.1f\n", name.c_str(), size, n, best,
                  best / (n * std::log2(n)) * 1e9);
      std::fflush(stdout);
      xs.push_back(std::log(n));
      ys.push_back(std::log(best));
    }
    const double k = double(xs.size());
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < xs.size(); ++i) {
      sx += xs[i];
      sy += ys[i];
      sxx += xs[i] * xs[i];
      sxy += xs[i] * ys[i];
    }
    const double exponent = (k * sxy - sx * sy) / (k * sxx - sx * sx);
    INFO(name << ": TB grows as N^" << exponent);
    CHECK(exponent < 1.5);
  }
}
