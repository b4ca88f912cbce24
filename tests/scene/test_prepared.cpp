// prepared_scene against the reference intersect(): the same answers on many random rays, and
// the id → kind / slot / bounds bookkeeping.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <iomanip>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <rayprobe/scene/intersect.hpp>
#include <rayprobe/scene/prepared.hpp>
#include <rayprobe/scene/spd/spd.hpp>

using namespace rayprobe::scene;

namespace {

struct random_source {
  std::mt19937_64 gen;
  explicit random_source(std::uint64_t seed) : gen(seed) {}
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(gen() >> 11) * 0x1.0p-53);
  }
  int integer(int lo, int hi) {
    return lo + static_cast<int>(gen() % static_cast<unsigned>(hi - lo + 1));
  }
  vec3 in_box(double h) { return vec3(uniform(-h, h), uniform(-h, h), uniform(-h, h)); }
  vec3 direction() {
    for (;;) {
      const vec3 v = in_box(1);
      const double l = glm::length(v);
      if (l > 0.1 && l <= 1) return v / l;
    }
  }
};

// A star-shaped planar polygon around c in the plane spanned by unit u, v: n vertices at random
// radii (non-convex in general).
std::vector<vec3> star(random_source& rnd, const vec3& c, const vec3& u, const vec3& v, int n,
                       double size) {
  std::vector<vec3> p;
  const double phase = rnd.uniform(0, 6.28);
  for (int i = 0; i < n; ++i) {
    const double a = phase + 2 * M_PI * i / n;
    const double r = size * rnd.uniform(0.3, 1.0);
    p.push_back(c + r * (std::cos(a) * u + std::sin(a) * v));
  }
  return p;
}

scene random_scene(std::uint64_t seed, int count) {
  random_source rnd(seed);
  scene s;
  for (int i = 0; i < count; ++i) {
    const vec3 c = rnd.in_box(5);
    const double size = rnd.uniform(0.2, 2.0);
    shape g;
    switch (i % 8) {
      case 0:
        g = sphere{c, size};
        break;
      case 1: {
        const vec3 apex = c + rnd.uniform(0.2, 4.0) * rnd.direction();
        const int variant = rnd.integer(0, 3);
        const double r0 = variant == 2 ? 0.0 : size;
        const double r1 = variant == 0 ? size : variant == 1 ? 0.0 : rnd.uniform(0.1, 1.5);
        g = cone{c, r0, apex, r1};
        break;
      }
      case 2:
      case 3:
        g = polygon{{c, c + size * rnd.direction(), c + size * rnd.direction()}};
        break;
      case 4:
      case 5: {
        const vec3 w = rnd.direction();
        const vec3 u = glm::normalize(glm::cross(w, rnd.direction()));
        const vec3 v = glm::cross(w, u);
        const int n = i % 16 == 4 ? 144 : rnd.integer(4, 20);
        std::vector<vec3> p = star(rnd, c, u, v, n, size);
        if (i % 8 == 4) {
          g = polygon{p};
        } else {
          std::vector<vec3> normals;
          for (std::size_t k = 0; k < p.size(); ++k) normals.push_back(w + 0.5 * rnd.direction());
          g = patch{p, normals};
        }
        break;
      }
      default: {
        std::vector<vec3> p = {c, c + size * rnd.direction(), c + size * rnd.direction()};
        const vec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
        std::vector<vec3> normals;
        for (int k = 0; k < 3; ++k) normals.push_back(glm::normalize(n) + 0.7 * rnd.direction());
        g = patch{p, normals};
      }
    }
    s.objects.push_back(object{g, 0});
  }
  return s;
}

// Whether either answer changes under tiny changes of the ray: then the ray is at a boundary (an
// edge or vertex it touches, a rim, a tangent, an end of the interval) and either answer is right.
bool near_boundary(const shape& g, const prepared_scene& p, std::uint32_t id, const ray& r,
                   double scale) {
  auto both = [&](const ray& q) {
    hit h;
    std::optional<hit> fast;
    if (p.intersect(id, q, h)) fast = h;
    return std::make_pair(intersect(g, q), fast);
  };
  const auto base = both(r);
  const double delta = 1e-7 * scale;
  for (int k = 0; k < 8; ++k) {
    ray q = r;
    if (k < 6)
      q.origin[k / 2] += (k % 2 ? -delta : delta);
    else if (k == 6)
      q.tmin = r.tmin - 1e-7 * (1 + std::abs(r.tmin)),
      q.tmax = r.tmax + 1e-7 * (1 + std::abs(r.tmax));
    else
      q.tmin = r.tmin + 1e-7 * (1 + std::abs(r.tmin)),
      q.tmax = r.tmax - 1e-7 * (1 + std::abs(r.tmax));
    const auto now = both(q);
    for (const auto& [h, b] :
         {std::make_pair(now.first, base.first), std::make_pair(now.second, base.second)}) {
      if (h.has_value() != b.has_value()) return true;
      if (h && std::abs(h->t - b->t) > 1e-5 * (1 + std::abs(b->t))) return true;
      if (h && glm::dot(h->shading_normal, b->shading_normal) < 1 - 1e-6) return true;
    }
  }
  return false;
}

struct tally {
  int rays = 0, hits = 0, agree = 0, boundary = 0;
};

// Compares the prepared and reference answers for one ray; counts in t.
void compare(const scene& s, const prepared_scene& p, std::uint32_t id, const ray& r, tally& t) {
  const shape& g = s.objects[id].geometry;
  const std::optional<hit> ref = intersect(g, r);
  hit h;
  const bool fast = p.intersect(id, r, h);
  CHECK(p.occludes(id, r) == fast);
  ++t.rays;
  if (fast) {
    ++t.hits;
    CHECK(std::isfinite(h.t));
    CHECK(h.t >= r.tmin);
    CHECK(h.t <= r.tmax);
    CHECK(std::abs(glm::length(h.geometric_normal) - 1) < 1e-12);
    CHECK(std::abs(glm::length(h.shading_normal) - 1) < 1e-12);
  }
  const double scale = bounds(g).diagonal() + glm::length(r.origin - bounds(g).centroid());
  bool same = ref.has_value() == fast;
  if (same && fast) {
    const double tol = 1e-9 * scale / glm::length(r.dir);
    same = std::abs(ref->t - h.t) <= tol &&
           glm::dot(ref->geometric_normal, h.geometric_normal) > 1 - 1e-9 &&
           glm::dot(ref->shading_normal, h.shading_normal) > 1 - 1e-7;
  }
  if (same) {
    ++t.agree;
    return;
  }
  const bool boundary = near_boundary(g, p, id, r, scale);
  INFO(std::setprecision(17) << "object " << id << " (" << name(p.kind(id)) << ") ray o=("
                             << r.origin.x << ", " << r.origin.y << ", " << r.origin.z << ") d=("
                             << r.dir.x << ", " << r.dir.y << ", " << r.dir.z << ") [" << r.tmin
                             << ", " << r.tmax << "] ref=" << (ref ? ref->t : -1.0)
                             << " fast=" << (fast ? h.t : -1.0));
  CHECK(boundary);
  ++t.boundary;
}

}  // namespace

TEST_CASE("prepared_scene: id bookkeeping", "[prepared]") {
  const scene s = random_scene(7, 64);
  const prepared_scene p(s);
  REQUIRE(p.size() == s.objects.size());
  aabb all;
  for (std::uint32_t id = 0; id < p.size(); ++id) {
    const shape& g = s.objects[id].geometry;
    CHECK(p.kind(id) == s.objects[id].kind());
    const aabb b = bounds(g);
    CHECK(p.bounds(id).lo == b.lo);
    CHECK(p.bounds(id).hi == b.hi);
    all.extend(b);
    const bool three =
        (std::holds_alternative<polygon>(g) && std::get<polygon>(g).vertices.size() == 3) ||
        (std::holds_alternative<patch>(g) && std::get<patch>(g).vertices.size() == 3);
    CHECK(p.is_triangle(id) == three);
  }
  CHECK(p.scene_bounds().lo == all.lo);
  CHECK(p.scene_bounds().hi == all.hi);
  CHECK(prepared_scene(scene{}).size() == 0);
}

TEST_CASE("prepared_scene agrees with the reference on random rays", "[prepared]") {
  const scene s = random_scene(2027, 160);
  const prepared_scene p(s);
  random_source rnd(99);
  tally all;
  for (std::uint32_t id = 0; id < p.size(); ++id) {
    const aabb b = p.bounds(id);
    const vec3 c = b.centroid();
    const double size = b.diagonal();
    for (int k = 0; k < 150; ++k) {
      ray r;
      // Origins around the object and, for a quarter of the rays, inside its box.
      r.origin = k % 4 == 0 ? c + 0.3 * size * rnd.in_box(1) : c + rnd.in_box(3 * size + 1);
      const vec3 target = c + 0.6 * size * rnd.in_box(1);
      r.dir = (target - r.origin) * rnd.uniform(0.01, 100.0);
      if (glm::length(r.dir) == 0) continue;
      // Some rays with -0.0 / 0 components, some clipped intervals.
      if (k % 7 == 0) r.dir[k % 3] = (k % 2 ? -0.0 : 0.0);
      if (k % 5 == 1) {
        const auto h = intersect(s.objects[id].geometry, r);
        const double t = h ? h->t : 1.0;
        r.tmin = rnd.uniform(0, 1.5) * t;
        r.tmax = r.tmin + rnd.uniform(0, 1.5) * t;
      }
      compare(s, p, id, r, all);
    }
  }
  INFO("rays " << all.rays << ", hits " << all.hits << ", boundary cases " << all.boundary);
  CHECK(all.hits > all.rays / 10);
  // Random rays almost never graze a boundary.
  CHECK(all.boundary <= all.rays / 1000);
}

TEST_CASE("prepared_scene agrees with the reference on rays aimed at edges, rims and silhouettes",
          "[prepared]") {
  const scene s = random_scene(4242, 120);
  const prepared_scene p(s);
  random_source rnd(5);
  tally all;
  for (std::uint32_t id = 0; id < p.size(); ++id) {
    const shape& g = s.objects[id].geometry;
    const aabb b = p.bounds(id);
    const double size = b.diagonal();
    for (int k = 0; k < 60; ++k) {
      vec3 target;
      if (const auto* sp = std::get_if<sphere>(&g)) {
        target = sp->center + sp->radius * rnd.direction();  // on the surface
      } else if (const auto* c = std::get_if<cone>(&g)) {
        // A point on a rim circle.
        const bool top = k % 2;
        const vec3 w = glm::normalize(c->apex - c->base);
        const vec3 u = glm::normalize(glm::cross(w, rnd.direction()));
        target = (top ? c->apex : c->base) + (top ? c->apex_radius : c->base_radius) * u;
      } else {
        const std::vector<vec3>& v = std::holds_alternative<polygon>(g)
                                         ? std::get<polygon>(g).vertices
                                         : std::get<patch>(g).vertices;
        const std::size_t e =
            static_cast<std::size_t>(rnd.integer(0, static_cast<int>(v.size()) - 1));
        const double f = k % 6 == 0 ? 0.0 : rnd.uniform(0, 1);  // a sixth at vertices
        target = v[e] + f * (v[(e + 1) % v.size()] - v[e]);
      }
      ray r;
      r.origin = target + rnd.in_box(2 * size + 1);
      r.dir = target - r.origin;
      if (k % 3 == 0) {
        // Tangent to the sphere at target, or skimming along the surface.
        const vec3 side = glm::cross(r.dir, rnd.direction());
        r.dir = glm::normalize(side);
        r.origin = target - 3.0 * size * r.dir;
      }
      compare(s, p, id, r, all);
    }
  }
  INFO("rays " << all.rays << ", hits " << all.hits << ", boundary cases " << all.boundary);
  REQUIRE(all.rays == 120 * 60);
  // A disagreement at a boundary is allowed ray by ray, not wholesale: here a quarter of the
  // rays (24.7%) disagree where a tiny move of the ray changes an answer, and 57.7% hit. A test
  // that gives up near edges, rims or tangents (missing within a tolerance of them) disagrees on
  // more of them, and hits fewer.
  CHECK(all.boundary <= all.rays * 27 / 100);
  CHECK(all.hits >= all.rays * 55 / 100);
}

TEST_CASE("prepared_scene: rays between two triangles of a random mesh never fall through",
          "[prepared]") {
  // A height-field grid of triangles (as in sombrero or mount); rays aimed at the grid's vertices
  // and edges must hit at least one triangle: the prepared triangle test is watertight. Slopes
  // of mesh and rays are kept below 90 degrees together, so no ray meets a silhouette edge, where
  // touching and missing are both right.
  random_source rnd(11);
  const int n = 12;
  std::vector<vec3> grid;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      grid.push_back(
          vec3(i / double(n), j / double(n), 0.05 * std::sin(7.0 * i / n) * std::cos(5.0 * j / n)));
  scene s;
  auto at = [&](int i, int j) { return grid[static_cast<std::size_t>(j * (n + 1) + i)]; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      s.objects.push_back(object{polygon{{at(i, j), at(i + 1, j), at(i + 1, j + 1)}}, 0});
      s.objects.push_back(object{polygon{{at(i, j), at(i + 1, j + 1), at(i, j + 1)}}, 0});
    }
  const prepared_scene p(s);
  int rays = 0, lost = 0;
  for (int k = 0; k < 3000; ++k) {
    const int i = rnd.integer(1, n - 1), j = rnd.integer(1, n - 1);
    const vec3 a = at(i, j);
    const vec3 b = k % 3 == 0 ? at(i + 1, j) : k % 3 == 1 ? at(i, j + 1) : at(i + 1, j + 1);
    const vec3 target = k % 4 == 0 ? a : a + rnd.uniform(0, 1) * (b - a);
    ray r;
    r.origin = target + vec3(rnd.uniform(-0.4, 0.4), rnd.uniform(-0.4, 0.4), rnd.uniform(0.8, 2)) *
                            (k % 2 ? 1.0 : -1.0);
    r.dir = target - r.origin;
    bool any = false;
    for (std::uint32_t id = 0; id < p.size() && !any; ++id) any = p.occludes(id, r);
    ++rays;
    lost += !any;
  }
  CHECK(rays == 3000);
  CHECK(lost == 0);
}

TEST_CASE("prepared_scene agrees with the reference on the SPD scenes at size 1", "[prepared]") {
  // Every SPD generator's output is valid, and the prepared tests answer as the reference on rays
  // from all over the scene toward each object. (Teapot at size 1 has zero-area triangles at the
  // spout tip, which validate() rejects; size 2 has none.)
  for (const spd::entry& e : spd::catalogue()) {
    const scene s = e.make(std::string(e.name) == "teapot" ? 2 : 1);
    INFO(e.name);
    REQUIRE_NOTHROW(validate(s));
    const prepared_scene p(s);
    REQUIRE(p.size() == s.objects.size());
    random_source rnd(17);
    const aabb sb = p.scene_bounds();
    tally all;
    for (std::uint32_t id = 0; id < p.size(); ++id) {
      const aabb b = p.bounds(id);
      for (int k = 0; k < 12; ++k) {
        ray r;
        r.origin = sb.centroid() + 0.5 * (sb.hi - sb.lo) * rnd.in_box(1.2);
        r.dir = b.centroid() + 0.5 * (b.hi - b.lo) * rnd.in_box(1.2) - r.origin;
        if (glm::length(r.dir) == 0) continue;
        compare(s, p, id, r, all);
      }
    }
    CHECK(all.hits > 0);
    CHECK(all.boundary <= all.rays / 100);
  }
}

TEST_CASE("prepared_scene: a polygon's bands give the crossings test's answer over all edges",
          "[prepared]") {
  // Star-shaped and gear-like outlines (runs of edges at equal y, vertices on band limits), and
  // points in and around them, on their vertices, edges and the lines through their vertices:
  // the banded test walks one band and must toggle exactly as the walk over every edge.
  random_source rnd(41);
  std::size_t points = 0, inside = 0, differ = 0, banded = 0;
  for (int shape = 0; shape < 60; ++shape) {
    const int n = 16 + rnd.integer(0, 200);
    std::vector<detail::vec2> v;
    if (shape % 2) {
      for (const vec3& p : star(rnd, vec3(0), vec3(1, 0, 0), vec3(0, 1, 0), n, 2.0))
        v.emplace_back(p.x, p.y);
    } else {
      const int teeth = n / 4;  // a gear: four vertices per tooth, on two radii
      for (int t = 0; t < teeth; ++t)
        for (int k = 0; k < 4; ++k) {
          const double a = 2 * M_PI * (t + k * 0.25) / teeth;
          const double r = (k == 1 || k == 2) ? 2.0 : 1.6;
          v.emplace_back(std::round(r * std::cos(a) * 64) / 64,
                         std::round(r * std::sin(a) * 64) / 64);
        }
    }
    detail::prepared_polygon g;
    g.normal = vec3(0, 0, 1);
    g.offset = 0;
    g.first = 0;
    g.count = static_cast<std::uint32_t>(v.size());
    g.axis0 = 0;
    g.axis1 = 1;
    detail::polygon_bands b;
    detail::add_polygon_bands(g, v.data(), b);
    banded += g.bands > 0;
    auto check = [&](double x, double y) {
      ray r;
      r.origin = vec3(x, y, 1);
      r.dir = vec3(0, 0, -1);
      double t, px, py;
      const bool got = detail::polygon_test(g, v.data(), b, r, t, px, py);
      const bool want = crossings_inside(
          v.size(), [&](std::size_t i) { return v[i].x; }, [&](std::size_t i) { return v[i].y; }, x,
          y);
      ++points;
      inside += want;
      differ += got != want;
    };
    for (int i = 0; i < 400; ++i) check(rnd.uniform(-2.5, 2.5), rnd.uniform(-2.5, 2.5));
    for (std::size_t i = 0; i < v.size(); ++i) {
      const detail::vec2& p = v[i];
      const detail::vec2& q = v[(i + 1) % v.size()];
      check(p.x, p.y);
      check(0.5 * (p.x + q.x), 0.5 * (p.y + q.y));
      check(rnd.uniform(-2.5, 2.5), p.y);
    }
    const double lo = g.band_lo;
    for (std::uint32_t k = 0; k <= g.bands; ++k)  // on the band limits
      check(rnd.uniform(-2.5, 2.5), lo + k / g.band_scale);
  }
  INFO(points << " points, " << inside << " inside, " << differ << " differ");
  CHECK(banded == 60);
  CHECK(inside > points / 5);
  CHECK(differ == 0);
}

TEST_CASE("prepared_scene: a ray's set-up gives every test's answer bit for bit", "[prepared]") {
  // The RSAs make a ray's set-up once per query (setup) and test many objects with it while the
  // interval shrinks; each answer must be the one the test without the set-up gives.
  const scene s = random_scene(77, 96);
  const prepared_scene p(s);
  random_source rnd(31);
  const double inf = std::numeric_limits<double>::infinity();
  int rays = 0, hits = 0, triangle_hits = 0;
  for (int k = 0; k < 3000; ++k) {
    ray r;
    r.origin = rnd.in_box(9);
    // Aimed at an object's box, so that many rays hit.
    const aabb& aim = p.bounds(static_cast<std::uint32_t>(k) % static_cast<std::uint32_t>(p.size()));
    r.dir = aim.centroid() + 0.5 * aim.diagonal() * rnd.in_box(1) - r.origin;
    switch (k % 10) {
      case 0:  // components of equal magnitude: the dominant axis is the first of them
        r.dir.y = (k % 20 ? -1 : 1) * std::abs(r.dir.x);
        break;
      case 1:
        r.dir[k % 3] = (k % 2 ? -0.0 : 0.0);
        break;
      case 2:
        r.dir = vec3(0.0);
        break;
      case 3:
        r.origin[k % 3] = k % 20 ? inf : std::nan("");
        break;
      default:
        break;
    }
    const prepared_scene::ray_setup rs = p.setup(r);
    CHECK(rs.finite == (k % 10 != 3));
    for (std::uint32_t id = 0; id < p.size(); ++id) {
      ray q = r;  // the interval changes after the set-up, the ray does not
      if (id % 3 == 1) q.tmax = rnd.uniform(0, 20);
      if (id % 3 == 2) q.tmin = rnd.uniform(0, 5);
      hit a, b;
      const bool plain = p.intersect(id, q, a);
      const bool set_up = p.intersect(id, q, rs, b);
      ++rays;
      REQUIRE(plain == set_up);
      CHECK(p.occludes(id, q) == p.occludes(id, q, rs));
      CHECK(p.occludes(id, q, rs) == plain);
      if (!plain) continue;
      ++hits;
      triangle_hits += p.is_triangle(id);
      CHECK(std::memcmp(&a.t, &b.t, sizeof a.t) == 0);
      CHECK(a.geometric_normal == b.geometric_normal);
      CHECK(a.shading_normal == b.shading_normal);
    }
  }
  INFO(rays << " tests, " << hits << " hits, " << triangle_hits << " of triangles");
  // Fixed seeds: 2082 hits, 217 of them on triangles.
  CHECK(hits >= 1000);
  CHECK(triangle_hits >= 100);
}
