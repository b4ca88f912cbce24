// The uniform grid RSA: answers against the naive oracle on SPD scenes for every rule, with and
// without mailboxes and with both overlap modes; the census; the resolution rules; rays along
// the axes with ±0 components, on cell planes, from inside, outside and past the box; settings;
// mailboxes used from several threads.

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <rayprobe/rsa/grid.hpp>
#include <rayprobe/rsa/naive.hpp>

#include "rsa_check.hpp"

using namespace rayprobe;
using rayprobe::scene::vec3;

namespace {

const char* const rules[] = {"regular", "woo", "klimaszewski"};

/// Scenes at reduced sizes, kept small for Debug and sanitizer runs.
const std::vector<std::pair<const char*, int>>& small_scenes() {
  static const std::vector<std::pair<const char*, int>> s = {
      {"balls", 2}, {"gears", 1},    {"jacks", 2},  {"lattice", 2}, {"mount", 2},
      {"rings", 1}, {"sombrero", 1}, {"teapot", 2}, {"tetra", 3},   {"tree", 4}};
  return s;
}

rsa_check::test_case& cached_case(const std::string& name, int size) {
  static std::vector<std::pair<std::string, rsa_check::test_case>> cache;
  const std::string key = name + ":" + std::to_string(size);
  for (auto& kv : cache)
    if (kv.first == key) return kv.second;
  cache.emplace_back(key, rsa_check::spd_case(name, size));
  return cache.back().second;
}

/// Rays parallel to the axes (±0 components), through cell planes and cell edges.
std::vector<scene::ray> axis_rays(const rsa::grid& g, std::uint64_t seed) {
  rsa_check::rng r(seed);
  std::vector<scene::ray> rays;
  const scene::aabb b = g.bounds();
  const auto n = g.resolution();
  const vec3 cell = (b.hi - b.lo) / vec3(n[0], n[1], n[2]);
  const double zeros[] = {0.0, -0.0};
  for (int k = 0; k < 60; ++k) {
    for (int axis = 0; axis < 3; ++axis)
      for (double sign : {1.0, -1.0}) {
        scene::ray q;
        vec3 o = r.in_box(rsa_check::grown(b, 0.05));
        // Every third ray runs along cell planes: its other coordinates sit exactly on them.
        if (k % 3 == 0)
          for (int i = 0; i < 3; ++i)
            if (i != axis) o[i] = b.lo[i] + cell[i] * double(r.next() % (n[i] + 1));
        q.origin = o;
        for (int i = 0; i < 3; ++i) q.dir[i] = zeros[r.next() & 1];
        q.dir[axis] = sign;
        rays.push_back(q);
        // A diagonal in a plane of two axes, the third component ±0.
        scene::ray d = q;
        d.dir[(axis + 1) % 3] = (r.next() & 1) ? 1.0 : -1.0;
        rays.push_back(d);
      }
  }
  return rays;
}

/// Rays from outside the box toward it, from outside away from it, passing beside it, and
/// starting inside it with finite ends inside it.
std::vector<scene::ray> inside_outside_rays(const scene::aabb& b, std::uint64_t seed) {
  rsa_check::rng r(seed);
  std::vector<scene::ray> rays;
  const double diag = b.diagonal();
  const vec3 c = b.centroid();
  for (int k = 0; k < 100; ++k) {
    const vec3 u = r.direction();
    scene::ray toward;
    toward.origin = c + 2 * diag * u;
    toward.dir = r.in_box(b) - toward.origin;
    rays.push_back(toward);
    scene::ray away = toward;
    away.dir = -away.dir;
    rays.push_back(away);
    scene::ray beside;
    beside.origin = toward.origin;
    beside.dir = glm::cross(u, r.direction());  // perpendicular to the way to the centre
    rays.push_back(beside);
    scene::ray inside;
    inside.origin = r.in_box(b);
    inside.dir = r.in_box(b) - inside.origin;
    inside.tmin = 0.25;
    inside.tmax = 0.75;
    rays.push_back(inside);
  }
  return rays;
}

/// The relative deviation of a grid's cell count from D·N that rounding each axis to the
/// nearest whole number can cause: the product of (n_i + 1/2) / n_i, less 1.
double within_rounding(const rsa::grid& g) {
  double f = 1;
  for (std::uint32_t n : g.resolution()) f *= (n + 0.5) / n;
  return f - 1;
}

/// A scene in the box [0, 4]³ (two small triangles at its corners) with the given polygons
/// added, and a grid of 4³ unit cells over it (regular rule), so that the planes x, y, z = 0..4
/// are the cell planes.
struct unit_cells {
  scene::scene source;
  std::shared_ptr<const scene::prepared_scene> prepared;
  std::unique_ptr<rsa::grid> grid;
  explicit unit_cells(const std::vector<std::vector<vec3>>& polygons) {
    scene::builder b(source);
    b.add(scene::polygon{{vec3(0, 0, 0), vec3(0.1, 0, 0), vec3(0, 0.1, 0)}});
    b.add(scene::polygon{{vec3(4, 4, 4), vec3(3.9, 4, 4), vec3(4, 3.9, 4)}});
    for (const auto& p : polygons) b.add(scene::polygon{p});
    prepared = std::make_shared<const scene::prepared_scene>(source);
    const double D = 64.0 / double(source.objects.size());
    grid = std::make_unique<rsa::grid>(
        prepared, source, rsa::settings("grid:rule=regular,D=" + rayprobe::number::shortest(D)));
    REQUIRE(grid->resolution() == std::array<std::uint32_t, 3>{4, 4, 4});
    REQUIRE(grid->bounds().lo == vec3(0));
    REQUIRE(grid->bounds().hi == vec3(4));
  }
  /// Whether cell (x, y, z) references object id.
  bool in(std::uint32_t id, std::uint32_t x, std::uint32_t y, std::uint32_t z) const {
    const auto ids = grid->objects_in(x, y, z);
    return std::find(ids.begin(), ids.end(), id) != ids.end();
  }
  /// The cells referencing object id, as "xyz" strings in cell order.
  std::vector<std::string> cells_of(std::uint32_t id) const {
    std::vector<std::string> out;
    for (std::uint32_t z = 0; z < 4; ++z)
      for (std::uint32_t y = 0; y < 4; ++y)
        for (std::uint32_t x = 0; x < 4; ++x)
          if (in(id, x, y, z))
            out.push_back(std::to_string(x) + std::to_string(y) + std::to_string(z));
    return out;
  }
};

/// A ray from `from` towards `to` (the point at t = 1).
scene::ray toward(const vec3& from, const vec3& to) {
  scene::ray r;
  r.origin = from;
  r.dir = to - from;
  return r;
}

}  // namespace

TEST_CASE("grid: agrees with naive on SPD scenes for every rule, mailbox and overlap", "[grid]") {
  for (const auto& [name, size] : small_scenes()) {
    const auto& tc = cached_case(name, size);
    // The oracle costs N tests a query: fewer rays for the larger scenes.
    const auto rays = rsa_check::test_rays(tc, tc.prepared->size() > 1000 ? 30 : 80, 17);
    for (const char* rule : rules)
      for (int mailbox : {0, 1}) {
        const std::string spec =
            std::string("grid:rule=") + rule + ",mailbox=" + std::to_string(mailbox);
        const rsa::grid g(tc.prepared, tc.source, rsa::settings(spec));
        const auto res = rsa_check::check_against_naive(*tc.prepared, g, rays);
        INFO(name << " " << size << " " << g.name() << ": " << res.summary());
        CHECK(res.ok());
        CHECK(res.closest.agree + res.closest.ties == rays.size());
      }
    // Bounding-box overlap (the prepared scene alone) is correct too, with more references.
    const rsa::grid exact(tc.prepared, tc.source, rsa::settings("grid"));
    const rsa::grid boxed(tc.prepared, rsa::settings("grid"));
    CHECK_FALSE(boxed.exact_overlap());
    CHECK(boxed.census().NER >= exact.census().NER);
    const auto res = rsa_check::check_against_naive(*tc.prepared, boxed, rays);
    INFO(name << " " << size << " " << boxed.name() << ": " << res.summary());
    CHECK(res.ok());
  }
}

TEST_CASE("grid: census identities", "[grid]") {
  for (const auto& [name, size] : small_scenes()) {
    const auto& tc = cached_case(name, size);
    for (const char* rule : rules) {
      const rsa::grid g(tc.prepared, tc.source, rsa::settings(std::string("grid:rule=") + rule));
      const census c = g.census();
      INFO(name << " " << g.name());
      const auto n = g.resolution();
      CHECK(c.NG == 0);
      CHECK(c.NE == std::uint64_t{n[0]} * n[1] * n[2]);
      CHECK(c.NE == g.cell_count());
      CHECK(c.NEE < c.NE);
      CHECK(c.NER >= tc.prepared->size());  // every object meets at least one cell
      std::uint64_t refs = 0, empty = 0;
      std::vector<int> seen(tc.prepared->size(), 0);
      for (std::uint32_t z = 0; z < n[2]; ++z)
        for (std::uint32_t y = 0; y < n[1]; ++y)
          for (std::uint32_t x = 0; x < n[0]; ++x) {
            const auto ids = g.objects_in(x, y, z);
            refs += ids.size();
            empty += ids.empty();
            for (std::size_t i = 0; i < ids.size(); ++i) {
              seen[ids[i]] = 1;
              if (i > 0) CHECK(ids[i - 1] < ids[i]);  // ascending, no duplicates
            }
          }
      CHECK(refs == c.NER);
      CHECK(empty == c.NEE);
      std::size_t all = 0;
      for (int s : seen) all += s;
      CHECK(all == tc.prepared->size());
    }
  }
}

TEST_CASE("grid: resolution rules", "[grid]") {
  const auto& tc = cached_case("tetra", 4);  // 256 triangles in a cube-like box
  const double N = double(tc.prepared->size());
  for (double D : {0.5, 1.0, 4.0}) {
    const std::string d = rayprobe::number::shortest(D);
    const rsa::grid reg(tc.prepared, tc.source, rsa::settings("grid:rule=regular,D=" + d));
    const rsa::grid woo(tc.prepared, tc.source, rsa::settings("grid:rule=woo,D=" + d));
    const rsa::grid kl(tc.prepared, tc.source, rsa::settings("grid:rule=klimaszewski,D=" + d));
    INFO("D=" << D);
    // regular: the scene box itself, about D·N cells.
    CHECK(reg.bounds().lo == tc.prepared->scene_bounds().lo);
    CHECK(reg.bounds().hi == tc.prepared->scene_bounds().hi);
    // Each axis the nearest whole number of cells to e_i·k, k = (D·N / V)^(1/3): so the count is
    // D·N up to that rounding (a factor 2 in the count would fail both).
    const vec3 es = tc.prepared->scene_bounds().extent();
    const double k = std::cbrt(D * N / (es.x * es.y * es.z));
    for (int i = 0; i < 3; ++i) CHECK(std::abs(reg.resolution()[i] - es[i] * k) <= 0.5);
    CHECK(double(reg.cell_count()) == Approx(D * N).epsilon(within_rounding(reg)));
    // woo: cubic cells, each axis the nearest whole number of cells of side (V / (D·N))^(1/3),
    // in a box holding the scene box.
    const vec3 e = woo.bounds().extent();
    const auto n = woo.resolution();
    CHECK(e.x / n[0] == Approx(e.y / n[1]).epsilon(1e-12));
    CHECK(e.x / n[0] == Approx(e.z / n[2]).epsilon(1e-12));
    for (int i = 0; i < 3; ++i) CHECK(std::abs(n[i] - es[i] * k) <= 0.5);
    CHECK(double(woo.cell_count()) == Approx(D * N).epsilon(within_rounding(woo)));
    CHECK(woo.bounds().lo.x <= tc.prepared->scene_bounds().lo.x);
    CHECK(woo.bounds().hi.z >= tc.prepared->scene_bounds().hi.z);
    // klimaszewski: about D·N cells, up to the rounding of each axis.
    CHECK(double(kl.cell_count()) == Approx(D * N).epsilon(within_rounding(kl)));
  }
  // Woo's rule on lattice:12 (8281 objects in a cube-like box): the nearest count per axis,
  // 20³ = 8000 cells; rounding up gave 21³ = 9261.
  {
    const auto lat = rsa_check::spd_case("lattice", 12);
    REQUIRE(lat.prepared->size() == 8281);
    const rsa::grid woo(lat.prepared, rsa::settings("grid:rule=woo,D=1"));
    CHECK(woo.resolution() == std::array<std::uint32_t, 3>{20, 20, 20});
  }
  // A flat scene (one square) gets one cell across its thickness and a padded box.
  scene::scene flat;
  scene::builder b(flat);
  for (int i = 0; i < 16; ++i)
    b.add(scene::polygon{{vec3(i, 0, 0), vec3(i + 1, 0, 0), vec3(i + 1, 1, 0), vec3(i, 1, 0)}});
  const auto pf = std::make_shared<const scene::prepared_scene>(flat);
  for (const char* rule : rules) {
    const rsa::grid g(pf, flat, rsa::settings(std::string("grid:rule=") + rule));
    INFO(g.name());
    CHECK(g.resolution()[2] == 1);
    CHECK(g.bounds().extent().z > 0);
    CHECK(g.resolution()[0] > g.resolution()[1]);
    const auto rays = rsa_check::random_rays(pf->scene_bounds(), 300, 3);
    const auto res = rsa_check::check_against_naive(*pf, g, rays);
    INFO(res.summary());
    CHECK(res.ok());
    CHECK(res.hits > 0);
  }
}

TEST_CASE("grid: axis-parallel rays with ±0 components and rays along cell planes", "[grid]") {
  for (const auto& [name, size] :
       {std::pair<const char*, int>{"tetra", 3}, {"gears", 1}, {"lattice", 2}, {"mount", 2}}) {
    const auto& tc = cached_case(name, size);
    for (const char* rule : rules)
      for (int mailbox : {0, 1}) {
        const rsa::grid g(tc.prepared, tc.source,
                          rsa::settings(std::string("grid:rule=") + rule +
                                        ",mailbox=" + std::to_string(mailbox)));
        const auto rays = axis_rays(g, 5);
        const auto res = rsa_check::check_against_naive(*tc.prepared, g, rays);
        INFO(name << " " << g.name() << ": " << res.summary());
        CHECK(res.ok());
        CHECK(res.hits > 0);
      }
  }
}

TEST_CASE("grid: rays from inside, from outside, away from and beside the box", "[grid]") {
  const auto& tc = cached_case("jacks", 2);
  const rsa::grid g(tc.prepared, tc.source, rsa::settings("grid"));
  const auto rays = inside_outside_rays(g.bounds(), 9);
  const auto res = rsa_check::check_against_naive(*tc.prepared, g, rays);
  INFO(res.summary());
  CHECK(res.ok());
  CHECK(res.hits > 0);
  // A ray pointing away from the box, or passing beside it, takes no step at all.
  scene::ray away;
  away.origin = g.bounds().hi + vec3(1);
  away.dir = vec3(1, 0.5, 0.25);
  query_counts c;
  CHECK_FALSE(g.closest(away, c).found());
  CHECK(g.occluded(away, c) == rsa::no_object);
  CHECK(c.steps == 0);
  CHECK(c.tests == 0);
  // An interval that ends before the box does not enter it either.
  scene::ray shortr;
  shortr.origin = g.bounds().lo - vec3(1);
  shortr.dir = vec3(1);
  shortr.tmax = 0.5;
  query_counts s;
  CHECK_FALSE(g.closest(shortr, s).found());
  CHECK(s.steps == 0);
  // Non-finite rays miss without a step.
  scene::ray bad;
  bad.dir = vec3(std::nan(""), 0, 1);
  query_counts b;
  CHECK_FALSE(g.closest(bad, b).found());
  CHECK(g.occluded(bad, b) == rsa::no_object);
  CHECK(b.steps == 0);
}

TEST_CASE("grid: counting conventions", "[grid]") {
  // Two unit spheres on the x axis, far apart: a ray along x enters every cell between them.
  scene::scene s;
  scene::builder b(s);
  b.add(scene::sphere{vec3(0, 0, 0), 1});
  b.add(scene::sphere{vec3(10, 0, 0), 1});
  const auto ps = std::make_shared<const scene::prepared_scene>(s);
  const rsa::grid g(ps, s, rsa::settings("grid:rule=regular,D=4"));
  CHECK(g.resolution()[0] > 1);
  scene::ray r;
  r.origin = vec3(-5, 0.01, 0.02);
  r.dir = vec3(1, 0, 0);
  query_counts c;
  const auto h = g.closest(r, c);
  REQUIRE(h.found());
  CHECK(h.id == 0);
  CHECK(h.hit.t == Approx(4.0).epsilon(1e-3));
  CHECK(c.steps == c.elementary_steps);  // no generic nodes
  CHECK(c.steps >= 1);
  CHECK(c.successes >= 1);
  CHECK(c.tests >= c.successes);
  // The ray from the middle toward +x: empty cells are crossed and counted as such.
  scene::ray mid;
  mid.origin = vec3(5, 0.01, 0.02);
  mid.dir = vec3(1, 0, 0);
  query_counts m;
  const auto hm = g.closest(mid, m);
  REQUIRE(hm.found());
  CHECK(hm.id == 1);
  // Any-hit stops at the first occluder.
  query_counts a;
  CHECK(g.occluded(r, a) == 0);
  CHECK(a.successes == 1);
}

TEST_CASE("grid: mailboxes skip repeated tests, per thread", "[grid][threads]") {
  const auto& tc = cached_case("balls", 2);  // the ground polygon lies in every cell
  const rsa::grid off(tc.prepared, tc.source, rsa::settings("grid:mailbox=0"));
  const rsa::grid on(tc.prepared, tc.source, rsa::settings("grid:mailbox=1"));
  CHECK(off.name() == "grid:rule=woo,D=1,mailbox=0,overlap=exact");
  CHECK(on.name() == "grid:rule=woo,D=1,mailbox=1,overlap=exact");
  const auto rays = rsa_check::random_rays(tc.prepared->scene_bounds(), 400, 21);
  std::uint64_t tests_off = 0, tests_on = 0, steps_off = 0, steps_on = 0;
  std::vector<rsa::closest_hit> want;
  for (const auto& r : rays) {
    query_counts a, b;
    want.push_back(off.closest(r, a));
    const auto h = on.closest(r, b);
    CHECK(h.id == want.back().id);
    tests_off += a.tests;
    tests_on += b.tests;
    steps_off += a.steps;
    steps_on += b.steps;
  }
  CHECK(steps_on == steps_off);
  CHECK(tests_on < tests_off);
  // Two threads querying the same grid, each with its own mailbox, and a second grid in between.
  const rsa::grid other(tc.prepared, tc.source, rsa::settings("grid:mailbox=1,rule=regular"));
  std::vector<int> wrong(2, 0);
  auto work = [&](int t) {
    for (int pass = 0; pass < 3; ++pass)
      for (std::size_t i = 0; i < rays.size(); ++i) {
        no_counts c;
        wrong[t] += on.closest(rays[i], c).id != want[i].id;
        wrong[t] += other.closest(rays[i], c).id != want[i].id;
      }
  };
  std::thread t0(work, 0), t1(work, 1);
  t0.join();
  t1.join();
  CHECK(wrong[0] == 0);
  CHECK(wrong[1] == 0);
}

TEST_CASE("grid: settings and errors", "[grid]") {
  const auto& tc = cached_case("tetra", 2);
  CHECK(rsa::grid(tc.prepared, rsa::settings("grid")).name() ==
        "grid:rule=woo,D=1,mailbox=0,overlap=box");
  CHECK(rsa::grid(tc.prepared, tc.source, rsa::settings("grid:D=2.5,rule=klimaszewski")).name() ==
        "grid:rule=klimaszewski,D=2.5,mailbox=0,overlap=exact");
  CHECK(rsa::grid(tc.prepared, tc.source, rsa::settings("grid:overlap=box")).exact_overlap() ==
        false);
  CHECK_THROWS_AS(rsa::grid(tc.prepared, rsa::settings("grid:rule=wo")), parse_error);
  CHECK_THROWS_WITH(rsa::grid(tc.prepared, rsa::settings("grid:rule=wo")),
                    Catch::Contains("expected regular, woo or klimaszewski"));
  CHECK_THROWS_AS(rsa::grid(tc.prepared, rsa::settings("grid:D=0")), parse_error);
  CHECK_THROWS_AS(rsa::grid(tc.prepared, rsa::settings("grid:D=x")), parse_error);
  CHECK_THROWS_AS(rsa::grid(tc.prepared, rsa::settings("grid:mailbox=2")), parse_error);
  CHECK_THROWS_AS(rsa::grid(tc.prepared, rsa::settings("grid:overlap=exact")), parse_error);
  CHECK_THROWS_AS(rsa::grid(tc.prepared, rsa::settings("grid:cells=9")), parse_error);
  CHECK_THROWS_AS(rsa::grid(nullptr, rsa::settings("grid")), usage_error);
  const auto other = rsa_check::spd_case("tetra", 1);
  CHECK_THROWS_AS(rsa::grid(tc.prepared, other.source, rsa::settings("grid")), usage_error);
  // 256 objects at D = 1e6 would be 2.6e8 cells: refused before anything is allocated.
  const auto& big = cached_case("tetra", 4);
  CHECK_THROWS_AS(rsa::grid(big.prepared, big.source, rsa::settings("grid:D=1e6")), resource_error);
}

TEST_CASE("grid: an empty scene is one empty cell that every ray misses", "[grid]") {
  const scene::scene empty;
  const auto ps = std::make_shared<const scene::prepared_scene>(empty);
  const rsa::grid g(ps, empty, rsa::settings("grid"));
  const census c = g.census();
  CHECK(c.NG == 0);
  CHECK(c.NE == 1);
  CHECK(c.NEE == 1);
  CHECK(c.NER == 0);
  scene::ray r;
  query_counts q;
  CHECK_FALSE(g.closest(r, q).found());
  CHECK(g.occluded(r, q) == rsa::no_object);
  CHECK(q.tests == 0);
}

TEST_CASE("grid: built into shooters, counted and timed agree", "[grid]") {
  const auto& tc = cached_case("mount", 2);
  const auto b = rsa::make_built(
      std::make_shared<const rsa::grid>(tc.prepared, tc.source, rsa::settings("grid:mailbox=1")),
      0.0);
  CHECK(b.name == "grid:rule=woo,D=1,mailbox=1,overlap=exact");
  CHECK(b.census.NE > 0);
  const auto res =
      rsa_check::check_against_naive(*tc.prepared, b, rsa_check::test_rays(tc, 100, 4));
  INFO(res.summary());
  CHECK(res.ok());
}

TEST_CASE("grid: an object only touching a cell's upper face is not in it", "[grid][boundary]") {
  // Ids 0 and 1 are the corner triangles that fix the box.
  const unit_cells u({
      // 2: a vertex on the plane x = 2, the rest above it: cell x = 2 only.
      {vec3(2, 1.5, 1.5), vec3(2.5, 1.2, 1.7), vec3(2.5, 1.8, 1.3)},
      // 3: a vertex on x = 2 from below: cell x = 1, and the point on the plane belongs to the
      // cell above it (the cell a ray lying in the plane visits).
      {vec3(2, 1.5, 2.5), vec3(1.5, 1.2, 2.7), vec3(1.5, 1.8, 2.3)},
      // 4: an edge on the plane y = 2, the rest above it: cell y = 2 only.
      {vec3(0.2, 2, 0.5), vec3(0.8, 2, 0.5), vec3(0.5, 2.6, 0.4)},
      // 5: an edge on the grid line x = y = 2, the rest in x < 2, y < 2: cells (1, 1) and, for
      // the line's points, (2, 2); not (1, 2) or (2, 1), which it only touches.
      {vec3(2, 2, 3.2), vec3(2, 2, 3.8), vec3(1.5, 1.6, 3.5)},
      // 6: a square in the cell plane z = 2: the cells above it (z = 2) only.
      {vec3(0.2, 0.2, 2), vec3(0.8, 0.2, 2), vec3(0.8, 0.8, 2), vec3(0.2, 0.8, 2)},
      // 7: a square in the top plane z = 4: the last cells (z = 3).
      {vec3(3.2, 3.2, 4), vec3(3.8, 3.2, 4), vec3(3.8, 3.8, 4), vec3(3.2, 3.8, 4)},
      // 8: a triangle in the plane x = 3 across the line y = 1: both cells y = 0, 1 at x = 3.
      {vec3(3, 0.5, 0.5), vec3(3, 1.5, 0.5), vec3(3, 1, 0.8)},
  });
  using v = std::vector<std::string>;
  CHECK(u.cells_of(2) == v{"211"});
  CHECK(u.cells_of(3) == v{"112", "212"});
  CHECK(u.cells_of(4) == v{"020"});
  CHECK(u.cells_of(5) == v{"113", "223"});
  CHECK(u.cells_of(6) == v{"002"});
  CHECK(u.cells_of(7) == v{"333"});
  CHECK(u.cells_of(8) == v{"300", "310"});
  const census c = u.grid->census();
  CHECK(c.NER == 12);  // the two corner triangles in one cell each, and the cells above
}

TEST_CASE("grid: rays on and across cell planes find objects lying in or touching them",
          "[grid][boundary]") {
  const unit_cells u({
      {vec3(2, 1.5, 1.5), vec3(2.5, 1.2, 1.7), vec3(2.5, 1.8, 1.3)},                 // 2, see above
      {vec3(2, 1.5, 2.5), vec3(1.5, 1.2, 2.7), vec3(1.5, 1.8, 2.3)},                 // 3
      {vec3(0.2, 2, 0.5), vec3(0.8, 2, 0.5), vec3(0.5, 2.6, 0.4)},                   // 4
      {vec3(2, 2, 3.2), vec3(2, 2, 3.8), vec3(1.5, 1.6, 3.5)},                       // 5
      {vec3(0.2, 0.2, 2), vec3(0.8, 0.2, 2), vec3(0.8, 0.8, 2), vec3(0.2, 0.8, 2)},  // 6
      {vec3(3.2, 3.2, 4), vec3(3.8, 3.2, 4), vec3(3.8, 3.8, 4), vec3(3.2, 3.8, 4)},  // 7
      {vec3(3, 0.5, 0.5), vec3(3, 1.5, 0.5), vec3(3, 1, 0.8)},                       // 8
  });
  const rsa::grid& g = *u.grid;
  std::vector<scene::ray> rays;
  // Rays lying in the plane x = 2 (direction x exactly 0) through triangle 3's vertex on it,
  // which touches the plane from below: the traversal visits the cells above the plane.
  for (const vec3& from : {vec3(2, -1, 2.5), vec3(2, 1.5, -1), vec3(2, 5, 5), vec3(2, 0, 4)})
    rays.push_back(toward(from, vec3(2, 1.5, 2.5)));
  // ... and through triangle 2's vertex, which touches it from above.
  for (const vec3& from : {vec3(2, -1, 1.5), vec3(2, 1.5, -1), vec3(2, 5, 5)})
    rays.push_back(toward(from, vec3(2, 1.5, 1.5)));
  // Rays in the plane y = 2 across triangle 4's edge, and across the edge from either side.
  for (double x : {0.3, 0.5, 0.7}) {
    rays.push_back(toward(vec3(x, 2, -1), vec3(x, 2, 0.5)));
    rays.push_back(toward(vec3(x, 1, 1), vec3(x, 2, 0.5)));
    rays.push_back(toward(vec3(x, 3, 1), vec3(x, 2, 0.5)));
  }
  // Rays in the planes x = 2 and y = 2 and along the line x = y = 2 through triangle 5's edge,
  // and diagonally through the line from every quadrant.
  for (double z : {3.3, 3.5, 3.7}) {
    rays.push_back(toward(vec3(2, -1, z - 1), vec3(2, 2, z)));
    rays.push_back(toward(vec3(-1, 2, z + 1), vec3(2, 2, z)));
    rays.push_back(toward(vec3(2, 2, -1), vec3(2, 2, z)));
    for (double sx : {-1.0, 1.0})
      for (double sy : {-1.0, 1.0}) rays.push_back(toward(vec3(2 + sx, 2 + sy, z), vec3(2, 2, z)));
  }
  // Rays across the squares in z = 2 and z = 4, upward, downward and at grazing angles, and
  // rays lying in their planes (which the exact tests never count as hits).
  for (const vec3& p : {vec3(0.5, 0.5, 2), vec3(0.2, 0.2, 2), vec3(0.8, 0.5, 2), vec3(3.5, 3.5, 4),
                        vec3(3.8, 3.8, 4)}) {
    for (double slope : {1.0, 1e-3, 1e-9}) {
      rays.push_back(toward(p + vec3(-1, 0.3, -slope), p));
      rays.push_back(toward(p + vec3(1, -0.2, slope), p));
      rays.push_back(toward(p + vec3(0.2, 1, slope), p));
    }
    rays.push_back(toward(p + vec3(-2, -0.5, 0), p));
    scene::ray up;
    up.origin = p - vec3(0, 0, 1);
    up.dir = vec3(0, 0, 1);
    rays.push_back(up);
    scene::ray down = up;
    down.origin = p + vec3(0, 0, 1);
    down.dir = vec3(0, 0, -1);
    rays.push_back(down);
  }
  // Rays across triangle 8 in the plane x = 3 along the line y = 1.
  for (double z : {0.55, 0.6, 0.7}) {
    rays.push_back(toward(vec3(2, 1, z), vec3(3, 1, z)));
    rays.push_back(toward(vec3(4, 1, z), vec3(3, 1, z)));
    rays.push_back(toward(vec3(2, 0, z), vec3(3, 1, z)));
  }
  const auto res = rsa_check::check_against_naive(*u.prepared, g, rays);
  INFO(res.summary());
  CHECK(res.ok());
  CHECK(res.closest.agree == rays.size());
  CHECK(res.hits >= rays.size() / 2);
  // In-plane rays through triangle 3's vertex that hit it first (from (2, -1, 2.5) and
  // (2, 0, 4); the others meet triangle 2 first or miss by the exact test): the grid finds it.
  for (int i : {0, 3}) {
    query_counts c;
    INFO(rsa_check::detail::describe(rays[i]));
    CHECK(g.closest(rays[i], c).id == 3);
  }
}

TEST_CASE("grid: a coordinate on a cell plane belongs to the cell above it", "[grid][boundary]") {
  // Planes that are not exact in binary: lo + k·cell rounds, and so may (x − lo)/cell.
  for (const auto& [lo, hi, n] : {std::tuple<double, double, std::uint32_t>{0.1, 0.7, 7},
                                  {-0.3, 0.9, 13},
                                  {1.0 / 3, 10.0 / 3, 29},
                                  {-7.7, 3.1, 97}}) {
    rsa::grid_layout layout;
    layout.n = {n, 1, 1};
    layout.box = scene::aabb{vec3(lo, 0, 0), vec3(hi, 1, 1)};
    const rsa::detail::grid_frame f(layout);
    for (std::uint32_t k = 0; k <= n; ++k) {
      const double p = f.plane(0, k);
      INFO("lo " << lo << " hi " << hi << " n " << n << " k " << k);
      CHECK(f.index(0, p) == std::min(k, n - 1));
      if (k > 0) CHECK(f.index(0, std::nextafter(p, -1e300)) == k - 1);
    }
  }
}

TEST_CASE("grid: a ray whose direction is too small to invert still crosses the cells it meets",
          "[grid][boundary]") {
  // Found by the adversarial check on gears:4: every component of the direction is subnormal, so
  // 1/d overflows on every axis; the ray meets triangle 3213, which lies in the cell plane z = 0.75
  // and so only in the cell above it, at t = 1.3e308. Counted as parallel to every plane, the
  // ray never left its first cell and missed it.
  const auto s = rayprobe::scene::spd::generate("gears", 4);
  const auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
  const rayprobe::rsa::naive nv(p);
  rayprobe::scene::ray r;
  r.origin = rayprobe::scene::vec3(0x1.7d5e1a01ac92p-3, -0x1.a7114a8ee149p-3, 0x1.7e4920e1f27e4p-1);
  r.dir = rayprobe::scene::vec3(-0x0.0016cb015e4fbp-1022, -0x0.011bb6a954ee5p-1022,
                                0x0.004bbeea16d38p-1022);
  rayprobe::no_counts c;
  const auto want = nv.closest(r, c);
  REQUIRE(want.id == 3213);
  for (const char* spec : {"grid", "grid:rule=regular", "grid:rule=woo,D=4"}) {
    CAPTURE(spec);
    const rayprobe::rsa::grid g(p, s, rayprobe::rsa::settings(spec));
    const auto got = g.closest(r, c);
    CHECK(got.id == want.id);
    CHECK(got.hit.t == want.hit.t);
    CHECK(g.occluded(r, c) != rayprobe::rsa::no_object);
    // the same ray scaled up by 2^1000: the same answer at t / 2^1000
    rayprobe::scene::ray big = r;
    for (int i = 0; i < 3; ++i) big.dir[i] = std::ldexp(r.dir[i], 1000);
    CHECK(g.closest(big, c).id == want.id);
  }
}
