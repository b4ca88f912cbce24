#include <catch2/catch.hpp>
#include <rayprobe/probe/decorators.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

// A small BVH written in another style (flat nodes, leaf and inner-node callables handed to the
// traversal, as madmann91/bvh does). It knows nothing of rayprobe; the test instruments it only by
// wrapping the callables it is given.
namespace foreign {

struct Vec {
  float x, y, z;
};
inline Vec operator-(Vec a, Vec b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline float dot(Vec a, Vec b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

struct Ray {
  Vec org, dir;
  float tmin, tmax;
};
struct Sphere {
  Vec c;
  float r;
};

struct Node {
  Vec lo, hi;
  bool leaf;
  std::uint32_t first, count;  // leaf: primitive range; inner: first = left child, right = left + 1
};

inline bool hit_box(const Node& n, const Ray& r) {
  float t0 = r.tmin, t1 = r.tmax;
  const float o[3] = {r.org.x, r.org.y, r.org.z}, d[3] = {r.dir.x, r.dir.y, r.dir.z};
  const float lo[3] = {n.lo.x, n.lo.y, n.lo.z}, hi[3] = {n.hi.x, n.hi.y, n.hi.z};
  for (int a = 0; a < 3; ++a) {
    const float inv = 1.0f / d[a];
    float ta = (lo[a] - o[a]) * inv, tb = (hi[a] - o[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

struct Bvh {
  std::vector<Node> nodes;
  std::vector<std::uint32_t> prims;

  void build(const std::vector<Sphere>& s, bool add_empty_leaf) {
    prims.resize(s.size());
    for (std::uint32_t i = 0; i < s.size(); ++i) prims[i] = i;
    nodes.clear();
    nodes.push_back({});
    split(s, 0, 0, static_cast<std::uint32_t>(s.size()));
    if (add_empty_leaf) {  // hang an empty leaf under a new root, beside the old root
      Node old = nodes[0];
      Node empty{nodes[0].lo, nodes[0].hi, true, 0, 0};
      nodes.push_back(old);
      nodes.push_back(empty);
      nodes[0] = Node{old.lo, old.hi, false, static_cast<std::uint32_t>(nodes.size() - 2), 0};
    }
  }
  void split(const std::vector<Sphere>& s, std::uint32_t at, std::uint32_t b, std::uint32_t e) {
    Vec lo{1e30f, 1e30f, 1e30f}, hi{-1e30f, -1e30f, -1e30f};
    for (std::uint32_t i = b; i < e; ++i) {
      const Sphere& p = s[prims[i]];
      lo = {std::min(lo.x, p.c.x - p.r), std::min(lo.y, p.c.y - p.r), std::min(lo.z, p.c.z - p.r)};
      hi = {std::max(hi.x, p.c.x + p.r), std::max(hi.y, p.c.y + p.r), std::max(hi.z, p.c.z + p.r)};
    }
    if (e - b <= 2) {
      nodes[at] = Node{lo, hi, true, b, e - b};
      return;
    }
    const int axis = (hi.x - lo.x > hi.y - lo.y) ? ((hi.x - lo.x > hi.z - lo.z) ? 0 : 2)
                                                 : ((hi.y - lo.y > hi.z - lo.z) ? 1 : 2);
    auto key = [&](std::uint32_t i) {
      return axis == 0 ? s[i].c.x : axis == 1 ? s[i].c.y : s[i].c.z;
    };
    const std::uint32_t m = (b + e) / 2;
    std::nth_element(prims.begin() + b, prims.begin() + m, prims.begin() + e,
                     [&](std::uint32_t p, std::uint32_t q) { return key(p) < key(q); });
    const auto left = static_cast<std::uint32_t>(nodes.size());
    nodes.push_back({});
    nodes.push_back({});
    nodes[at] = Node{lo, hi, false, left, 0};
    split(s, left, b, m);
    split(s, left + 1, m, e);
  }

  /// Visits nodes whose box the ray meets; leaf_fn(begin, end, ray) returns true to stop early.
  template <class Leaf, class Inner>
  void intersect(Ray& ray, Leaf&& leaf_fn, Inner&& inner_fn) const {
    std::uint32_t stack[64];
    int top = 0;
    stack[top++] = 0;
    while (top) {
      const Node& n = nodes[stack[--top]];
      if (n.leaf) {
        if (leaf_fn(n.first, n.first + n.count, ray)) return;
        continue;
      }
      inner_fn(n);
      for (std::uint32_t c = n.first; c < n.first + 2; ++c)
        if (hit_box(nodes[c], ray)) stack[top++] = c;
    }
  }
};

inline std::optional<float> hit_sphere(const Sphere& s, const Ray& r) {
  const Vec oc = r.org - s.c;
  const float a = dot(r.dir, r.dir), b = dot(oc, r.dir), c = dot(oc, oc) - s.r * s.r;
  const float disc = b * b - a * c;
  if (disc < 0) return std::nullopt;
  const float q = std::sqrt(disc);
  for (float t : {(-b - q) / a, (-b + q) / a})
    if (t >= r.tmin && t <= r.tmax) return t;
  return std::nullopt;
}

}  // namespace foreign

namespace {

struct scene {
  std::vector<foreign::Sphere> spheres;
  foreign::Bvh bvh;
};

scene make_scene(bool empty_leaf) {
  scene s;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-10, 10);
  for (int i = 0; i < 300; ++i)
    s.spheres.push_back({{u(rng), u(rng), u(rng)}, 0.3f + 0.5f * std::fabs(u(rng)) / 10});
  s.bvh.build(s.spheres, empty_leaf);
  return s;
}

std::vector<foreign::Ray> make_rays(int n) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<foreign::Ray> rays;
  for (int i = 0; i < n; ++i)
    rays.push_back({{0, 0, -20}, {u(rng) * 0.5f, u(rng) * 0.5f, 1}, 0, 1e30f});
  return rays;
}

// Expected counts by a second, hand-instrumented run of the same traversal.
struct manual {
  std::uint64_t queries = 0, hits = 0, steps = 0, leaves = 0, empty = 0, tests = 0, ok = 0;
};

}  // namespace

TEST_CASE("decorators instrument a foreign BVH without editing its traversal") {
  const scene s = make_scene(true);
  const auto rays = make_rays(2000);

  // The user's own callables, as they were before instrumentation.
  auto test = rayprobe::count_tests([&](std::uint32_t prim, const foreign::Ray& r) {
    return foreign::hit_sphere(s.spheres[prim], r);
  });
  auto leaf = rayprobe::count_leaves(
      [&](std::uint32_t b, std::uint32_t e, foreign::Ray& r) {
        for (std::uint32_t i = b; i < e; ++i)
          if (auto t = test(s.bvh.prims[i], r)) r.tmax = *t;
        return false;
      },
      [](std::uint32_t b, std::uint32_t e, const foreign::Ray&) { return e - b; });
  auto inner = rayprobe::count_inner([](const foreign::Node&) {});
  auto closest = rayprobe::count_queries([&](foreign::Ray r) -> std::optional<float> {
    const float far = r.tmax;
    s.bvh.intersect(r, leaf, inner);
    return r.tmax < far ? std::optional<float>(r.tmax) : std::nullopt;
  });

  rayprobe::counts_since window;
  std::uint64_t found = 0;
  for (const auto& r : rays)
    if (closest(rayprobe::query_kind::primary, r)) ++found;
  const rayprobe::counts c = window.elapsed();

  // The same traversal counted by hand, and the answers checked against brute force.
  manual m;
  for (auto r : rays) {
    ++m.queries;
    const float far = r.tmax;
    s.bvh.intersect(
        r,
        [&](std::uint32_t b, std::uint32_t e, foreign::Ray& rr) {
          ++m.steps;
          ++m.leaves;
          m.empty += b == e;
          for (std::uint32_t i = b; i < e; ++i) {
            ++m.tests;
            if (auto t = foreign::hit_sphere(s.spheres[s.bvh.prims[i]], rr)) {
              ++m.ok;
              rr.tmax = *t;
            }
          }
          return false;
        },
        [&](const foreign::Node&) { ++m.steps; });
    m.hits += r.tmax < far;
    float best = far;
    foreign::Ray b = r;
    b.tmax = far;
    for (const auto& sp : s.spheres)
      if (auto t = foreign::hit_sphere(sp, b)) best = std::min(best, *t);
    REQUIRE(best == (r.tmax < far ? r.tmax : far));
  }

  CHECK(c.issued(rayprobe::query_kind::primary) == m.queries);
  CHECK(c.hits(rayprobe::query_kind::primary) == m.hits);
  CHECK(found == m.hits);
  CHECK(c[rayprobe::counter::steps] == m.steps);
  CHECK(c[rayprobe::counter::elementary_steps] == m.leaves);
  CHECK(c[rayprobe::counter::empty_steps] == m.empty);
  CHECK(c[rayprobe::counter::tests] == m.tests);
  CHECK(c[rayprobe::counter::successes] == m.ok);
  CHECK(m.empty > 0);       // the empty leaf is visited by rays that enter the root
  CHECK(m.hits > 100);      // the scene is hit often enough to matter
  CHECK(m.tests > m.hits);  // and the BVH is not ideal
}

TEST_CASE("any-hit queries, custom predicates and timed decorators") {
  const scene s = make_scene(false);
  const auto rays = make_rays(500);
  auto test = rayprobe::time_tests([&](std::uint32_t prim, const foreign::Ray& r) {
    return foreign::hit_sphere(s.spheres[prim], r);
  });
  auto occluded = rayprobe::time_queries([&](foreign::Ray r) {
    bool hit = false;
    s.bvh.intersect(
        r,
        [&](std::uint32_t b, std::uint32_t e, foreign::Ray& rr) {
          for (std::uint32_t i = b; i < e; ++i)
            if (test(s.bvh.prims[i], rr)) return hit = true;
          return false;
        },
        [](const foreign::Node&) {});
    return hit;
  });
  // A result type that is not contextually bool: a predicate says what a hit is.
  auto distance =
      rayprobe::count_queries([](float t) { return t; }, [](float t) { return t >= 0; });

  rayprobe::counts_since window;
  std::uint64_t blocked = 0;
  for (const auto& r : rays) blocked += occluded(rayprobe::query_kind::shadow, r);
  CHECK(distance(rayprobe::query_kind::other, -1.0f) == -1.0f);
  CHECK(distance(rayprobe::query_kind::other, 2.0f) == 2.0f);
  const auto c = window.elapsed();
  CHECK(c.issued(rayprobe::query_kind::shadow) == rays.size());
  CHECK(c.hits(rayprobe::query_kind::shadow) == blocked);
  CHECK(c.issued(rayprobe::query_kind::other) == 2);
  CHECK(c.hits(rayprobe::query_kind::other) == 1);
  CHECK(c[rayprobe::counter::timed_queries] == rays.size());
  CHECK(c[rayprobe::counter::query_ticks] > 0);
  CHECK(c[rayprobe::counter::timed_tests] == c[rayprobe::counter::tests]);
  CHECK(c[rayprobe::counter::test_ticks] > 0);
  CHECK(c[rayprobe::counter::test_ticks] <
        c[rayprobe::counter::query_ticks]);  // tests are inside queries
}

TEST_CASE("a decorated callable returns references and values unchanged") {
  int x = 5;
  auto ref = rayprobe::count_tests([&]() -> int& { return x; });
  int& r = ref();
  r = 9;
  CHECK(x == 9);
  auto val = rayprobe::count_tests([] { return std::optional<int>(3); });
  CHECK(*val() == 3);
}
