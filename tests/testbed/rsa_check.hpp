#pragma once
/// \file tests/testbed/rsa_check.hpp
/// Shared by the RSA tests: seeded ray generators (random rays in a scene's box, finite segments,
/// rays from a scene's view, shadow rays towards its lights) and the check of an RSA or a shooter
/// against the naive oracle.
///
/// Typical use:
///   auto tc = rsa_check::spd_case("balls", 1);
///   rayprobe::rsa::bvh b(tc.prepared, rayprobe::rsa::settings("bvh"));
///   auto res = rsa_check::check_against_naive(*tc.prepared, b, rsa_check::test_rays(tc, 500, 1));
///   INFO(res.summary());
///   CHECK(res.ok());

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <rayprobe/probe/counters.hpp>
#include <rayprobe/rsa/naive.hpp>
#include <rayprobe/rsa/shooter.hpp>
#include <rayprobe/scene/prepared.hpp>
#include <rayprobe/scene/spd/spd.hpp>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

namespace rsa_check {

using rayprobe::scene::aabb;
using rayprobe::scene::prepared_scene;
using rayprobe::scene::ray;
using rayprobe::scene::vec3;

/// A deterministic generator (splitmix64): the same seed gives the same numbers everywhere.
class rng {
 public:
  explicit rng(std::uint64_t seed) : s_(seed) {}
  /// The next 64 random bits.
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Uniform point in the box.
  vec3 in_box(const aabb& b) {
    return vec3(uniform(b.lo.x, b.hi.x), uniform(b.lo.y, b.hi.y), uniform(b.lo.z, b.hi.z));
  }
  /// Uniform unit direction.
  vec3 direction() {
    const double z = uniform(-1, 1);
    const double phi = uniform(0, 6.283185307179586);
    const double s = std::sqrt(std::max(0.0, 1 - z * z));
    return vec3(s * std::cos(phi), s * std::sin(phi), z);
  }

 private:
  std::uint64_t s_;
};

/// The box grown by `fraction` of its extent on every side (a point box grown by 1).
inline aabb grown(const aabb& b, double fraction) {
  if (b.empty()) return aabb{vec3(-1), vec3(1)};
  vec3 e = b.extent() * fraction;
  for (int i = 0; i < 3; ++i)
    if (e[i] == 0) e[i] = fraction > 0 ? 1 : 0;
  return aabb{b.lo - e, b.hi + e};
}

/// n rays with origins uniform in the box grown by 10% and uniform unit directions, [0, inf].
inline std::vector<ray> random_rays(const aabb& box, std::size_t n, std::uint64_t seed) {
  rng g(seed);
  const aabb b = grown(box, 0.1);
  std::vector<ray> rays(n);
  for (ray& r : rays) {
    r.origin = g.in_box(b);
    r.dir = g.direction();
  }
  return rays;
}

/// n shadow-like rays: origin and end uniform in the box, dir = end - origin, [0, 1].
inline std::vector<ray> segment_rays(const aabb& box, std::size_t n, std::uint64_t seed) {
  rng g(seed);
  const aabb b = grown(box, 0.0);
  std::vector<ray> rays;
  rays.reserve(n);
  while (rays.size() < n) {
    ray r;
    r.origin = g.in_box(b);
    r.dir = g.in_box(b) - r.origin;
    r.tmax = 1;
    if (r.dir != vec3(0)) rays.push_back(r);
  }
  return rays;
}

/// n × n rays from the view's eye with unit directions spread over the corner rays of its image
/// (the outermost at ±tan(angle/2)·w/(w-1), docs/method.md §6), [0, inf]; n ≥ 2.
inline std::vector<ray> view_rays(const rayprobe::scene::view& v, int n) {
  const vec3 w = glm::normalize(v.from - v.at);
  const vec3 u = glm::normalize(glm::cross(v.up, w));
  const vec3 up = glm::cross(w, u);
  const double half = std::tan(v.angle * 3.141592653589793 / 360.0) *
                      (v.width > 1 ? double(v.width) / (v.width - 1) : 1.0);
  std::vector<ray> rays;
  rays.reserve(static_cast<std::size_t>(n) * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = -half + 2 * half * i / (n - 1);
      const double y = half - 2 * half * j / (n - 1);
      ray r;
      r.origin = v.from;
      r.dir = glm::normalize(-w + x * u + y * up);
      rays.push_back(r);
    }
  return rays;
}

/// For every ray that hits (by the naive RSA), one ray per light from the hit point, moved by
/// 1e-6 × the scene diagonal along the geometric normal to the light's side: dir = light - start,
/// [0, 1].
inline std::vector<ray> shadow_rays(const prepared_scene& s,
                                    const std::vector<rayprobe::scene::light>& lights,
                                    const std::vector<ray>& rays) {
  auto keep = std::shared_ptr<const prepared_scene>(&s, [](const prepared_scene*) {});
  const rayprobe::rsa::naive oracle(keep);
  const double eps = 1e-6 * std::max(s.scene_bounds().diagonal(), 1e-300);
  std::vector<ray> out;
  for (const ray& r : rays) {
    rayprobe::no_counts c;
    const auto h = oracle.closest(r, c);
    if (!h.found()) continue;
    const vec3 p = r.at(h.hit.t);
    for (const auto& l : lights) {
      const vec3 n = h.hit.geometric_normal;
      const vec3 start = p + (glm::dot(n, l.position - p) >= 0 ? eps : -eps) * n;
      ray q;
      q.origin = start;
      q.dir = l.position - start;
      q.tmax = 1;
      if (q.dir != vec3(0)) out.push_back(q);
    }
  }
  return out;
}

/// A generated scene and its prepared form, shared as the RSAs expect.
struct test_case {
  rayprobe::scene::scene source;
  std::shared_ptr<const prepared_scene> prepared;
};

/// The SPD scene `name` at size factor `size`, prepared.
inline test_case spd_case(const std::string& name, int size) {
  test_case t;
  t.source = rayprobe::scene::spd::generate(name, size);
  t.prepared = std::make_shared<const prepared_scene>(t.source);
  return t;
}

/// A mix for a test case: n random rays, n segments, about n rays from the view, and the shadow
/// rays of the view rays towards the scene's lights.
inline std::vector<ray> test_rays(const test_case& t, std::size_t n, std::uint64_t seed) {
  std::vector<ray> rays = random_rays(t.prepared->scene_bounds(), n, seed);
  const auto seg = segment_rays(t.prepared->scene_bounds(), n, seed + 1);
  rays.insert(rays.end(), seg.begin(), seg.end());
  const int side = std::max(2, static_cast<int>(std::sqrt(double(n))));
  const auto view = view_rays(t.source.camera, side);
  rays.insert(rays.end(), view.begin(), view.end());
  const auto shadow = shadow_rays(*t.prepared, t.source.lights, view);
  rays.insert(rays.end(), shadow.begin(), shadow.end());
  return rays;
}

/// Agreement of one kind of query with the oracle.
struct agreement {
  std::size_t agree = 0;  ///< same answer (closest: same id and distance; any-hit: both or neither)
  std::size_t ties = 0;   ///< closest: another id at the same distance (within 1e-9 relative)
  std::size_t disagree = 0;  ///< anything else
};

/// The outcome of check_against_naive over a set of rays (each ray asked both queries).
struct check_result {
  std::size_t queries = 0;           ///< rays checked
  std::size_t hits = 0;              ///< rays the oracle finds a closest hit for
  std::size_t occluded = 0;          ///< rays the oracle finds occluded
  agreement closest;                 ///< closest-hit queries
  agreement any;                     ///< any-hit (occluded) queries
  std::size_t counts_mismatch = 0;   ///< answers that differ between query_counts and no_counts
  std::size_t count_violations = 0;  ///< counts that contradict the answer (e.g. a hit, no success)
  /// Sums of the counted run (RSAs only; shooters commit to the global totals instead).
  std::uint64_t steps = 0, elementary_steps = 0, empty_steps = 0, tests = 0, successes = 0;
  std::vector<std::string> failures;  ///< the first few failures, described

  /// No disagreement, no mismatch, no violation.
  bool ok() const {
    return closest.disagree == 0 && any.disagree == 0 && counts_mismatch == 0 &&
           count_violations == 0;
  }
  /// One paragraph for INFO().
  std::string summary() const {
    std::ostringstream o;
    o << queries << " rays, " << hits << " hits, " << occluded
      << " occluded; closest: " << closest.agree << " agree, " << closest.ties << " ties, "
      << closest.disagree << " disagree; any-hit: " << any.agree << " agree, " << any.disagree
      << " disagree; counts mismatch " << counts_mismatch << ", count violations "
      << count_violations;
    for (const auto& f : failures) o << "\n  " << f;
    return o.str();
  }
};

namespace detail {

inline std::string describe(const ray& r) {
  std::ostringstream o;
  o.precision(17);
  o << "ray o=(" << r.origin.x << ", " << r.origin.y << ", " << r.origin.z << ") d=(" << r.dir.x
    << ", " << r.dir.y << ", " << r.dir.z << ") t=[" << r.tmin << ", " << r.tmax << "]";
  return o.str();
}

inline std::string describe(const rayprobe::rsa::closest_hit& h) {
  if (!h.found()) return "miss";
  std::ostringstream o;
  o.precision(17);
  o << "id " << h.id << " at t=" << h.hit.t;
  return o.str();
}

inline bool same(const rayprobe::rsa::closest_hit& a, const rayprobe::rsa::closest_hit& b) {
  return a.id == b.id && (!a.found() || a.hit.t == b.hit.t);
}

/// Answers of the thing checked: an RSA (both instantiations), a shooter, or a built_rsa.
template <class T>
struct answers {
  rayprobe::rsa::closest_hit closest, closest_uncounted;
  std::uint32_t any = rayprobe::rsa::no_object, any_uncounted = rayprobe::rsa::no_object;
  rayprobe::query_counts closest_counts, any_counts;
  bool counted = false;
};

template <class T>
answers<T> ask(const T& x, const ray& r) {
  answers<T> a;
  using rayprobe::query_kind;
  const rayprobe::rsa::query_key key{};
  if constexpr (std::is_same_v<T, rayprobe::rsa::built_rsa>) {
    a.closest = x.counted->closest(r, query_kind::other, key);
    a.closest_uncounted = x.timed->closest(r, query_kind::other, key);
    a.any = x.counted->occluded(r, query_kind::shadow, key);
    a.any_uncounted = x.timed->occluded(r, query_kind::shadow, key);
  } else if constexpr (std::is_base_of_v<rayprobe::rsa::shooter, T>) {
    a.closest = a.closest_uncounted = x.closest(r, query_kind::other, key);
    a.any = a.any_uncounted = x.occluded(r, query_kind::shadow, key);
  } else {
    rayprobe::no_counts n1, n2;
    a.closest = x.closest(r, a.closest_counts);
    a.closest_uncounted = x.closest(r, n1);
    a.any = x.occluded(r, a.any_counts);
    a.any_uncounted = x.occluded(r, n2);
    a.counted = true;
  }
  return a;
}

}  // namespace detail

/// Checks `x` — an RSA (closest/occluded templated on Counts), a shooter, or a built_rsa — against
/// the naive RSA over `rays`: each ray is asked a closest-hit and an any-hit query. An RSA is also
/// run with both query_counts and no_counts (the answers must be identical) and its counts checked
/// against its answers; a built_rsa's counted and timed shooters must agree.
template <class T>
check_result check_against_naive(const prepared_scene& s, const T& x, const std::vector<ray>& rays,
                                 std::size_t max_failures = 5) {
  auto keep = std::shared_ptr<const prepared_scene>(&s, [](const prepared_scene*) {});
  const rayprobe::rsa::naive oracle(keep);
  check_result res;
  auto fail = [&](const std::string& what, const ray& r) {
    if (res.failures.size() < max_failures)
      res.failures.push_back(what + " for " + detail::describe(r));
  };
  for (const ray& r : rays) {
    ++res.queries;
    rayprobe::no_counts nc;
    const auto want = oracle.closest(r, nc);
    const std::uint32_t want_any = oracle.occluded(r, nc);
    res.hits += want.found();
    res.occluded += want_any != rayprobe::rsa::no_object;
    const auto got = detail::ask(x, r);

    // Closest hit.
    if (detail::same(want, got.closest)) {
      ++res.closest.agree;
    } else if (want.found() && got.closest.found() && got.closest.id < s.size() &&
               std::abs(want.hit.t - got.closest.hit.t) <=
                   1e-9 * std::max(std::abs(want.hit.t), std::abs(got.closest.hit.t))) {
      ++res.closest.ties;
    } else {
      ++res.closest.disagree;
      fail("closest: naive " + detail::describe(want) + ", got " + detail::describe(got.closest),
           r);
    }
    // Any hit: the same yes/no, and an id given must really occlude.
    const bool got_any = got.any != rayprobe::rsa::no_object;
    if (got_any != (want_any != rayprobe::rsa::no_object) ||
        (got_any && (got.any >= s.size() || !s.occludes(got.any, r)))) {
      ++res.any.disagree;
      fail("occluded: naive " +
               std::to_string(int64_t(want_any == rayprobe::rsa::no_object ? -1 : want_any)) +
               ", got " + std::to_string(int64_t(got_any ? int64_t(got.any) : -1)),
           r);
    } else {
      ++res.any.agree;
    }
    // Counted and uncounted runs answer alike.
    if (!detail::same(got.closest, got.closest_uncounted) || got.any != got.any_uncounted) {
      ++res.counts_mismatch;
      fail("counted and uncounted answers differ", r);
    }
    if (got.counted) {
      const auto& cc = got.closest_counts;
      const auto& ac = got.any_counts;
      res.steps += cc.steps + ac.steps;
      res.elementary_steps += cc.elementary_steps + ac.elementary_steps;
      res.empty_steps += cc.empty_steps + ac.empty_steps;
      res.tests += cc.tests + ac.tests;
      res.successes += cc.successes + ac.successes;
      const bool bad =
          // A closest hit needs a successful test; a successful test means a hit exists.
          (got.closest.found() != (cc.successes > 0)) || cc.successes > cc.tests ||
          // Any-hit stops at its first success.
          (got_any ? ac.successes != 1 : ac.successes != 0) || ac.successes > ac.tests ||
          cc.elementary_steps > cc.steps || cc.empty_steps > cc.elementary_steps ||
          ac.elementary_steps > ac.steps || ac.empty_steps > ac.elementary_steps;
      if (bad) {
        ++res.count_violations;
        fail("counts contradict the answer (closest " + std::to_string(cc.tests) + " tests, " +
                 std::to_string(cc.successes) + " successes; any-hit " + std::to_string(ac.tests) +
                 " tests, " + std::to_string(ac.successes) + " successes)",
             r);
      }
    }
  }
  return res;
}

}  // namespace rsa_check
