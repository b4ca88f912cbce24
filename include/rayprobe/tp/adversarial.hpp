#pragma once
/// \file tp/adversarial.hpp
/// Adversarial rays: a seeded generator of hard queries per scene, in named classes, and the
/// check of any number of RSAs (as shooters) against the naive oracle on them, closest-hit and
/// any-hit, with every answer sorted into agreement, tie, invalid or disagreement.
///
/// Typical use:
///   tp::adversarial_generator gen(scene, *prepared, seed);
///   auto rep = tp::check_adversarial(*prepared, gen, {{"bvh", bvh.timed}}, {}, "tetra:2");
///   std::cout << tp::adversarial_table({rep}, false);
///
/// Outcomes of one query against one RSA (the worse of its closest-hit and any-hit outcomes):
/// * agreement — closest: the same object as naive, or both miss; any-hit: both occluded (the
///   RSA's occluder passes the exact test) or neither;
/// * tie — not the same answer, but one a tolerance can explain: two hits at distances equal
///   within δt, a hit within δt of tmin or tmax where naive has none (or a farther one), an
///   any-hit answer consistent with a closest hit so explained, or the RSA's answer is naive's
///   answer for the ray moved by δ (the interval widened or narrowed by δt, or the origin moved
///   by ±δ along an axis), or a hit at that answer's distance within δt; or, object by object,
///   every object naive hits before the RSA's answer (more than δt before it, or anywhere for a
///   miss) fails its exact test on one of those moved rays, and the object the RSA names passes
///   it on the ray or on one of them, or its surface lies within δ of the RSA's hit point (the
///   point at the RSA's distance, give or take δt) — the rounding of an RSA whose tests are its
///   own (a float test across a shared edge or vertex); an any-hit occluder whose exact test
///   fails on the ray and on every moved ray is a tie when the ray, over its interval widened by
///   δt, passes within δ of its surface (spheres, polygons and patches are measured; cones,
///   which every RSA here tests exactly, are not); a closest hit on a face whose plane holds the
///   ray (within tol in angle and δ in offset) is a tie when the ray passes within δ of the face
///   before naive's first hit on an object that is not missable (its distance is not checked,
///   since a float test's distance on such a ray is a ratio of rounding errors), and such a face
///   counts as missable. δ = tol·(D + M), D the scene diagonal, M the origin's largest
///   coordinate magnitude; δt = δ/|dir| + tol·|t|. tol is per RSA: 1e-9 for RSAs in double
///   precision, 1e-4 for Embree's native float mode;
/// * invalid — a query with a NaN or infinite origin or direction component, a zero direction,
///   or a NaN interval bound: every RSA, naive included, must answer "no hit" (or throw
///   rayprobe::error, a rejection) to both queries;
/// * disagreement — anything else: a bug in an RSA or a test.
///
/// Naive's any-hit answer is taken to be "occluded" exactly when its closest hit exists (both
/// call the same exact tests over the same interval), which halves the oracle's cost.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "../method/text_table.hpp"
#include "../probe/error.hpp"
#include "../rsa/naive.hpp"
#include "../rsa/shooter.hpp"
#include "../scene/prepared.hpp"
#include "../scene/scene.hpp"
#include "../probe/timer.hpp"
#include "detail/adversarial_distance.hpp"
#include "detail/adversarial_geometry.hpp"
#include "detail/adversarial_rays.hpp"
#include "detail/tiles.hpp"
#include "progress.hpp"

namespace rayprobe::tp {

/// The classes of adversarial queries.
enum class adversarial_class : std::uint8_t {
  axis,          ///< axis-parallel directions with +0.0 / -0.0 components
  edge,          ///< through a point of an edge shared by two faces
  along_edge,    ///< along a shared edge, in its faces' planes
  vertex,        ///< through (or from) a vertex shared by two faces
  graze_sphere,  ///< tangent to a sphere
  graze_cone,    ///< tangent to a cone or cylinder, or along its ruling
  on_surface,    ///< origin on a surface
  on_plane,      ///< origin on a grid cell plane or a kd-tree split candidate
  inside,        ///< origin inside an object
  long_interval,   ///< [tmin, tmax] from -inf or far below 0 to +inf or far beyond the scene
  short_interval,  ///< [tmin, tmax] around a hit, down to a single point or empty
  huge,          ///< origins far away, directions of huge magnitude
  tiny,          ///< tiny and subnormal directions and coordinates
  invalid,       ///< NaN / Inf components, a zero direction, a NaN bound
};

/// Number of classes.
inline constexpr std::size_t adversarial_class_count = 14;

/// Display name of a class, e.g. "graze-sphere".
inline const char* name(adversarial_class c) {
  static const char* const names[adversarial_class_count] = {
      "axis",     "edge",   "along-edge", "vertex", "graze-sphere", "graze-cone", "on-surface",
      "on-plane", "inside", "long",       "short",  "huge",         "tiny",       "invalid"};
  return names[static_cast<std::size_t>(c)];
}

/// True for a query no RSA can answer with a hit: a non-finite origin or direction component, a
/// zero direction, or a NaN interval bound.
inline bool invalid_query(const scene::ray& r) {
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(r.origin[k]) || !std::isfinite(r.dir[k])) return true;
  if (r.dir.x == 0 && r.dir.y == 0 && r.dir.z == 0) return true;
  return std::isnan(r.tmin) || std::isnan(r.tmax);
}

/// One generated query: the ray and its class.
struct adversarial_query {
  scene::ray ray;
  adversarial_class cls = adversarial_class::axis;
};

/// Generates the adversarial queries of a scene; query i depends only on the scene, the seed and
/// i (not on the thread count or on other queries). Classes the scene has nothing for (no
/// sphere: no graze-sphere; no cone: no graze-cone; no face: no edge classes) are left out, and
/// the others take turns: query i is of class classes()[i % classes().size()].
class adversarial_generator {
 public:
  /// Over the scene `s` and its prepared form `p` (the same objects in the same order).
  adversarial_generator(const scene::scene& s, const scene::prepared_scene& p,
                        std::uint64_t seed = 1)
      : geo_(detail::read_geometry(s, p)), seed_(seed) {
    if (s.objects.size() != p.size())
      RAYPROBE_THROW(usage_error("rayprobe.adversarial",
                                 "the scene has " + std::to_string(s.objects.size()) +
                                     " objects, its prepared form " + std::to_string(p.size())));
    eye_ = s.camera.from;
    for (std::size_t i = 0; i < adversarial_class_count; ++i) {
      const auto c = static_cast<adversarial_class>(i);
      const bool faces = !geo_.faces.empty();
      if ((c == adversarial_class::edge || c == adversarial_class::along_edge ||
           c == adversarial_class::vertex) && !faces)
        continue;
      if (c == adversarial_class::graze_sphere && geo_.spheres.empty()) continue;
      if (c == adversarial_class::graze_cone && geo_.cones.empty()) continue;
      classes_.push_back(c);
    }
  }

  /// Query number i.
  adversarial_query query(std::uint64_t i) const {
    std::uint64_t mix = seed_ ^ 0xA5A5A5A5DEADBEEFull;
    detail::adv_rng g{detail::splitmix64(mix) ^ (i * 0xD1B54A32D192ED03ull)};
    g.next();
    adversarial_query q;
    q.cls = classes_[i % classes_.size()];
    const detail::adv_context c{&geo_, eye_};
    using C = adversarial_class;
    switch (q.cls) {
      case C::axis: q.ray = detail::ray_axis(c, g); break;
      case C::edge: q.ray = detail::ray_edge(c, g); break;
      case C::along_edge: q.ray = detail::ray_along_edge(c, g); break;
      case C::vertex: q.ray = detail::ray_vertex(c, g); break;
      case C::graze_sphere: q.ray = detail::ray_graze_sphere(c, g); break;
      case C::graze_cone: q.ray = detail::ray_graze_cone(c, g); break;
      case C::on_surface: q.ray = detail::ray_on_surface(c, g); break;
      case C::on_plane: q.ray = detail::ray_on_plane(c, g); break;
      case C::inside: q.ray = detail::ray_inside(c, g); break;
      case C::long_interval: q.ray = detail::ray_long(c, g); break;
      case C::short_interval: q.ray = detail::ray_short(c, g); break;
      case C::huge: q.ray = detail::ray_huge(c, g); break;
      case C::tiny: q.ray = detail::ray_tiny(c, g); break;
      case C::invalid: q.ray = detail::ray_invalid(c, g); break;
    }
    return q;
  }
  /// The classes this scene's queries take turns in.
  const std::vector<adversarial_class>& classes() const { return classes_; }
  /// Every object's shape, by id.
  const std::vector<scene::shape>& shapes() const { return geo_.shapes; }
  /// The seed.
  std::uint64_t seed() const { return seed_; }

 private:
  detail::adv_geometry geo_;
  std::vector<adversarial_class> classes_;
  std::uint64_t seed_;
  scene::vec3 eye_{0};
};

/// The reference RSA settings the adversarial check covers by default: every grid rule,
/// mailboxes and overlap test, the kd-tree with and without its mailbox and perfect clipping,
/// the BVH with its default and its smallest leaves.
inline std::vector<std::string> adversarial_reference_specs() {
  return {"grid", "grid:rule=regular,mailbox=1", "grid:rule=klimaszewski,overlap=box", "kdtree",
          "kdtree:mb=1,clip=box", "bvh", "bvh:leaf=1,bins=4"};
}

/// An RSA to check: its name, a shooter, and its tolerance factor tol (see the file comment).
struct adversarial_rsa {
  std::string name;
  std::shared_ptr<const rsa::shooter> shooter;
  double tolerance = 1e-9;
  /// The queries the RSA can be asked (empty: all). A query it cannot is not asked: a rejection
  /// when the query is invalid, a disagreement ("refused") when it is valid. For an RSA that
  /// would crash on some valid rays, e.g. one whose foreign library asserts on their range.
  std::function<bool(const scene::ray&)> accepts;
};

/// Counts of outcomes over a set of queries.
struct adversarial_tally {
  std::uint64_t queries = 0;         ///< queries asked (each both closest-hit and any-hit)
  std::uint64_t agreements = 0;      ///< both answers agree with naive
  std::uint64_t ties = 0;            ///< a tie in at least one answer, no disagreement
  std::uint64_t invalid = 0;         ///< invalid queries answered "no hit" or rejected throughout
  std::uint64_t disagreements = 0;   ///< a disagreement in at least one answer
  std::uint64_t closest_ties = 0, closest_disagreements = 0;  ///< of the closest-hit answers
  std::uint64_t any_ties = 0, any_disagreements = 0;          ///< of the any-hit answers
  std::uint64_t rejected = 0;        ///< invalid queries the RSA threw an error for or refused
  std::uint64_t refused = 0;         ///< valid queries not asked (adversarial_rsa::accepts)
  std::uint64_t naive_hits = 0;      ///< queries naive finds a hit for

  /// Adds another tally.
  void add(const adversarial_tally& o) {
    queries += o.queries;
    agreements += o.agreements;
    ties += o.ties;
    invalid += o.invalid;
    disagreements += o.disagreements;
    closest_ties += o.closest_ties;
    closest_disagreements += o.closest_disagreements;
    any_ties += o.any_ties;
    any_disagreements += o.any_disagreements;
    rejected += o.rejected;
    refused += o.refused;
    naive_hits += o.naive_hits;
  }
};

/// A query that did not agree, described (hex floats, so it can be replayed exactly).
struct adversarial_example {
  std::uint64_t index = 0;  ///< query number
  adversarial_class cls = adversarial_class::axis;
  bool disagreement = true;  ///< false: a tie
  std::string text;
};

/// The outcome for one RSA: totals, per class, and the first few disagreements and ties.
struct adversarial_rsa_result {
  std::string name;
  double tolerance = 0;
  adversarial_tally total;
  std::array<adversarial_tally, adversarial_class_count> by_class{};
  std::vector<adversarial_example> examples;  ///< in query order, disagreements first
};

/// The outcome of check_adversarial on one scene.
struct adversarial_report {
  std::string scene;
  std::size_t objects = 0;
  std::uint64_t seed = 0;
  std::uint64_t queries = 0;
  double seconds = 0;  ///< wall time of the check
  std::vector<adversarial_class> classes;
  std::vector<adversarial_rsa_result> rsas;
};

/// Settings of check_adversarial.
struct adversarial_settings {
  std::uint64_t count = 10000;  ///< queries
  unsigned threads = 1;         ///< worker threads; 0: the hardware's count
  std::size_t examples = 5;     ///< disagreements (and, as many, ties) kept per RSA
  progress_fn progress;         ///< told of each finished unit of 1024 queries
};

namespace detail {

/// x as a hex float ("nan", "inf" as such).
inline std::string hexfloat(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%a", x);
  return b;
}

/// A ray as "o=(..) d=(..) t=[..]" in hex floats.
inline std::string describe_ray(const scene::ray& r) {
  std::string s = "o=(" + hexfloat(r.origin.x) + ", " + hexfloat(r.origin.y) + ", " +
                  hexfloat(r.origin.z) + ") d=(" + hexfloat(r.dir.x) + ", " + hexfloat(r.dir.y) +
                  ", " + hexfloat(r.dir.z) + ") t=[" + hexfloat(r.tmin) + ", " + hexfloat(r.tmax) +
                  "]";
  return s;
}

/// A closest-hit answer as text.
inline std::string describe_hit(const rsa::closest_hit& h) {
  if (!h.found()) return "miss";
  char b[64];
  std::snprintf(b, sizeof b, "id %u at t=%.17g", h.id, h.hit.t);
  return b;
}

/// Outcome of one answer.
enum class adv_outcome : std::uint8_t { agree, tie, disagree };

/// |dir| without overflow or underflow.
inline double safe_length(const scene::vec3& d) {
  const double m = std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
  if (!(m > 0)) return 0;
  const scene::vec3 u = d / m;
  return m * std::sqrt(glm::dot(u, u));
}

/// The comparison of RSAs with the oracle on one query: the oracle's answer and, computed when
/// first needed, its answers for the ray moved by the tolerance.
class adv_judge {
 public:
  /// `shapes`: the objects' shapes by id (for the distance rule; null: no distance rule).
  adv_judge(const scene::prepared_scene& s, const rsa::naive& oracle, const scene::ray& r,
            double diagonal, const std::vector<scene::shape>* shapes = nullptr)
      : s_(s), oracle_(oracle), r_(r), diagonal_(diagonal), shapes_(shapes) {
    rayprobe::no_counts nc;
    want_ = oracle_.closest(r_, nc);
  }
  const rsa::closest_hit& want() const { return want_; }

  /// Outcome of a closest-hit answer `got` with tolerance factor tol.
  adv_outcome closest(const rsa::closest_hit& got, double tol) {
    if (got.id == want_.id) return adv_outcome::agree;
    if (got.found() && got.id >= s_.size()) return adv_outcome::disagree;
    const double dt = delta_t(tol, got);
    if (got.found() && want_.found() && std::abs(got.hit.t - want_.hit.t) <= dt)
      return adv_outcome::tie;
    // A hit at an end of the interval, within the tolerance, where naive has none or a farther one.
    if (got.found() && (!want_.found() || got.hit.t < want_.hit.t) &&
        (std::abs(got.hit.t - r_.tmin) <= dt || std::abs(got.hit.t - r_.tmax) <= dt))
      return adv_outcome::tie;
    // Naive's answer for a moved ray: the same object, or another at the same distance.
    for (const rsa::closest_hit& m : moved(tol))
      if (m.id == got.id || (got.found() && m.found() && std::abs(got.hit.t - m.hit.t) <= dt))
        return adv_outcome::tie;
    // Each object naive hits before the RSA's answer could be missed by a moved ray, and the
    // object the RSA names is hit by the ray or a moved one: the RSA's own rounding, object by
    // object.
    if (got.found() ? (real_hit(got.id, tol) || near_hit(got, dt, tol)) &&
                          all_missable(got.hit.t - dt, tol)
                    : all_missable(r_.tmax, tol))
      return adv_outcome::tie;
    // A face whose plane the ray lies in, which the ray passes within δ of before the first
    // object naive hits that no moved ray misses: the face may be met first, and a float test's
    // distance on such a ray is not a measurement.
    if (got.found() && in_plane(got.id, tol) &&
        near(got.id, r_.tmin - dt, first_unmissable(tol) + dt, tol))
      return adv_outcome::tie;
    return adv_outcome::disagree;
  }

  /// Outcome of an any-hit answer `got` (an object id or rsa::no_object); `closest` is the same
  /// RSA's closest-hit answer to the query and `closest_tie` whether it was a tie.
  adv_outcome any(std::uint32_t got, double tol, const rsa::closest_hit& closest,
                  bool closest_tie) {
    const bool want_any = want_.found();
    if (got != rsa::no_object && got >= s_.size()) return adv_outcome::disagree;
    // Consistent with the RSA's own closest hit, which the tolerance explained.
    if (closest_tie && (got != rsa::no_object) == closest.found() && want_any != closest.found())
      return adv_outcome::tie;
    if (got == rsa::no_object) {
      if (!want_any) return adv_outcome::agree;
      for (const rsa::closest_hit& m : moved(tol))
        if (!m.found()) return adv_outcome::tie;
      if (all_missable(r_.tmax, tol)) return adv_outcome::tie;
      return adv_outcome::disagree;
    }
    if (s_.occludes(got, r_)) return want_any ? adv_outcome::agree : adv_outcome::disagree;
    // The occluder named fails the exact test on this ray: a tie if it passes on a moved one.
    moved(tol);
    for (const scene::ray& q : moved_rays_)
      if (s_.occludes(got, q)) return adv_outcome::tie;
    // Or the ray passes within δ of its surface: a float test's rounding of a graze.
    const double dt = delta_t(tol, rsa::closest_hit{});
    if (near(got, r_.tmin - dt, r_.tmax + dt, tol)) return adv_outcome::tie;
    return adv_outcome::disagree;
  }

 private:
  /// Whether the object's exact test fails on one of the moved rays.
  bool missable(std::uint32_t id, double tol) {
    // A face whose plane holds the ray: a hit on it is a matter of rounding either way.
    if (in_plane(id, tol)) return true;
    moved(tol);
    for (const scene::ray& q : moved_rays_)
      if (!s_.occludes(id, q)) return true;
    return false;
  }
  /// Whether the exact test of the object passes on the ray or on one of the moved rays.
  bool real_hit(std::uint32_t id, double tol) {
    if (s_.occludes(id, r_)) return true;
    moved(tol);
    for (const scene::ray& q : moved_rays_)
      if (s_.occludes(id, q)) return true;
    return false;
  }
  /// Whether the ray passes within δ of object id's surface over [t0, t1] (cones are not
  /// measured; see passes_near).
  bool near(std::uint32_t id, double t0, double t1, double tol) const {
    const scene::shape* g = shape(id);
    return g && passes_near(*g, s_.bounds(id), r_, t0, t1, delta(tol));
  }
  /// Whether object id is a face whose plane holds the ray (in_face_plane).
  bool in_plane(std::uint32_t id, double tol) const {
    const scene::shape* g = shape(id);
    return g && in_face_plane(*g, r_, tol, delta(tol));
  }
  /// Object id's shape, or null without shapes.
  const scene::shape* shape(std::uint32_t id) const {
    return shapes_ && id < shapes_->size() ? &(*shapes_)[id] : nullptr;
  }
  /// Whether the RSA's hit point (its distance give or take dt, inside the interval widened by
  /// dt) lies within δ of the named object's surface.
  bool near_hit(const rsa::closest_hit& got, double dt, double tol) const {
    double t0 = r_.tmin - dt, t1 = r_.tmax + dt;
    if (std::isfinite(got.hit.t)) {
      t0 = std::max(t0, got.hit.t - dt);
      t1 = std::min(t1, got.hit.t + dt);
    }
    return t0 <= t1 && near(got.id, t0, t1, tol);
  }
  /// The distance of the nearest hit naive finds on an object that is not missable (tmax if
  /// there is none).
  double first_unmissable(double tol) {
    double first = r_.tmax;
    for (std::uint32_t id = 0; id < s_.size(); ++id) {
      scene::hit h;
      if (s_.intersect(id, r_, h) && h.t < first && !missable(id, tol)) first = h.t;
    }
    return first;
  }
  /// Whether every object the ray hits before `limit` is missable.
  bool all_missable(double limit, double tol) {
    scene::ray q = r_;
    q.tmax = std::min(limit, r_.tmax);
    if (!(q.tmin <= q.tmax)) return true;
    for (std::uint32_t id = 0; id < s_.size(); ++id)
      if (s_.occludes(id, q) && !missable(id, tol)) return false;
    return true;
  }
  double delta(double tol) const {
    const double m = std::max({std::abs(r_.origin.x), std::abs(r_.origin.y),
                               std::abs(r_.origin.z)});
    return tol * (diagonal_ + m);
  }
  double delta_t(double tol, const rsa::closest_hit& got) const {
    const double len = safe_length(r_.dir);
    double dt = len > 0 ? delta(tol) / len : scene::infinity;
    double t = 0;
    if (want_.found()) t = std::max(t, std::abs(want_.hit.t));
    if (got.found() && std::isfinite(got.hit.t)) t = std::max(t, std::abs(got.hit.t));
    return dt + tol * t;
  }
  /// The oracle's answers for the ray moved by the tolerance tol (computed once per tol).
  const std::vector<rsa::closest_hit>& moved(double tol) {
    if (moved_tol_ == tol) return moved_;
    moved_tol_ = tol;
    moved_.clear();
    moved_rays_.clear();
    const double d = delta(tol);
    const double dt = delta_t(tol, rsa::closest_hit{});
    scene::ray wide = r_, narrow = r_;
    wide.tmin -= dt;
    wide.tmax += dt;
    narrow.tmin += dt;
    narrow.tmax -= dt;
    moved_rays_.push_back(wide);
    if (narrow.tmin <= narrow.tmax) moved_rays_.push_back(narrow);
    for (int k = 0; k < 3; ++k)
      for (double sgn : {-1.0, 1.0}) {
        scene::ray q = r_;
        q.origin[k] += sgn * d;
        moved_rays_.push_back(q);
        q.tmin -= dt;  // and widened, for hits at the ends of the interval
        q.tmax += dt;
        moved_rays_.push_back(q);
      }
    rayprobe::no_counts nc;
    for (const scene::ray& q : moved_rays_) moved_.push_back(oracle_.closest(q, nc));
    return moved_;
  }

  const scene::prepared_scene& s_;
  const rsa::naive& oracle_;
  scene::ray r_;
  double diagonal_;
  const std::vector<scene::shape>* shapes_;
  rsa::closest_hit want_;
  double moved_tol_ = -1;
  std::vector<rsa::closest_hit> moved_;
  std::vector<scene::ray> moved_rays_;
};

}  // namespace detail

/// Asks every RSA of `rsas` the first st.count queries of `gen` (closest-hit and any-hit each)
/// and compares each answer with the naive RSA over `s` (see the file comment for the outcomes).
/// Exceptions of an RSA on a valid query count as disagreements; counts do not depend on the
/// thread count.
inline adversarial_report check_adversarial(const scene::prepared_scene& s,
                                            const adversarial_generator& gen,
                                            const std::vector<adversarial_rsa>& rsas,
                                            const adversarial_settings& st = {},
                                            const std::string& scene_name = "") {
  for (const adversarial_rsa& a : rsas)
    if (!a.shooter)
      RAYPROBE_THROW(usage_error("rayprobe.adversarial", "'" + a.name + "': no shooter given"));
  if (gen.shapes().size() != s.size())
    RAYPROBE_THROW(usage_error("rayprobe.adversarial",
                               "the generator's scene has " + std::to_string(gen.shapes().size()) +
                                   " objects, the prepared scene " + std::to_string(s.size())));
  auto keep = std::shared_ptr<const scene::prepared_scene>(&s, [](const scene::prepared_scene*) {});
  const rsa::naive oracle(keep);
  const double diagonal = s.scene_bounds().diagonal() > 0 ? s.scene_bounds().diagonal() : 1.0;

  adversarial_report rep;
  rep.scene = scene_name;
  rep.objects = s.size();
  rep.seed = gen.seed();
  rep.queries = st.count;
  rep.classes = gen.classes();
  rep.rsas.resize(rsas.size());
  for (std::size_t i = 0; i < rsas.size(); ++i) {
    rep.rsas[i].name = rsas[i].name;
    rep.rsas[i].tolerance = rsas[i].tolerance;
  }
  constexpr std::uint64_t unit = 1024;
  const std::uint64_t units = (st.count + unit - 1) / unit;
  std::mutex m;
  rayprobe::stopwatch<> w;
  detail::run_units(units, st.threads, st.progress, [&](std::size_t u, const std::atomic<bool>& stop) {
    std::vector<adversarial_rsa_result> local(rsas.size());
    std::vector<std::size_t> dis_kept(rsas.size(), 0), ties_kept(rsas.size(), 0);
    const std::uint64_t first = u * unit, last = std::min(st.count, first + unit);
    const rayprobe::query_key key{static_cast<std::uint32_t>(u), 0};
    for (std::uint64_t i = first; i < last && !stop.load(std::memory_order_relaxed); ++i) {
      const adversarial_query q = gen.query(i);
      const scene::ray& r = q.ray;
      const bool bad = invalid_query(r);
      detail::adv_judge judge(s, oracle, r, diagonal, &gen.shapes());
      const auto ci = static_cast<std::size_t>(q.cls);
      for (std::size_t k = 0; k < rsas.size(); ++k) {
        adversarial_tally t;
        t.queries = 1;
        t.naive_hits = judge.want().found();
        rsa::closest_hit got;
        std::uint32_t got_any = rsa::no_object;
        std::string error;
        bool threw = false;
        const bool refused = rsas[k].accepts && !rsas[k].accepts(r);
        try {
          if (refused)
            RAYPROBE_THROW(usage_error("rayprobe.adversarial", "refused: outside the RSA's range"));
          got = rsas[k].shooter->closest(r, query_kind::other, key);
          got_any = rsas[k].shooter->occluded(r, query_kind::shadow, key);
        } catch (const rayprobe::error& e) {
          threw = true;
          error = e.what();
        } catch (const std::exception& e) {
          threw = true;
          error = std::string("not a rayprobe::error: ") + e.what();
        }
        std::string what;
        if (bad) {
          const bool rejected = threw && error.rfind("not a rayprobe::error", 0) != 0;
          if ((!threw && !got.found() && got_any == rsa::no_object && !judge.want().found()) ||
              (rejected && !judge.want().found())) {
            t.invalid = 1;
            t.rejected = rejected;
          } else {
            t.disagreements = 1;
            t.closest_disagreements = got.found() || threw || judge.want().found();
            t.any_disagreements = got_any != rsa::no_object || threw;
            what = threw ? "invalid query: threw " + error
                         : "invalid query: naive " + detail::describe_hit(judge.want()) + ", got " +
                               detail::describe_hit(got) + ", occluder " +
                               (got_any == rsa::no_object ? std::string("none")
                                                          : std::to_string(got_any));
          }
        } else if (threw) {
          t.disagreements = t.closest_disagreements = t.any_disagreements = 1;
          t.refused = refused;
          what = "threw " + error;
        } else {
          const detail::adv_outcome oc = judge.closest(got, rsas[k].tolerance);
          const detail::adv_outcome oa =
              judge.any(got_any, rsas[k].tolerance, got, oc == detail::adv_outcome::tie);
          t.closest_ties = oc == detail::adv_outcome::tie;
          t.closest_disagreements = oc == detail::adv_outcome::disagree;
          t.any_ties = oa == detail::adv_outcome::tie;
          t.any_disagreements = oa == detail::adv_outcome::disagree;
          if (t.closest_disagreements || t.any_disagreements)
            t.disagreements = 1;
          else if (t.closest_ties || t.any_ties)
            t.ties = 1;
          else
            t.agreements = 1;
          if (!t.agreements)
            what = "closest: naive " + detail::describe_hit(judge.want()) + ", got " +
                   detail::describe_hit(got) + "; any-hit: naive " +
                   (judge.want().found() ? "occluded" : "none") + ", got " +
                   (got_any == rsa::no_object ? std::string("none") : std::to_string(got_any));
        }
        adversarial_rsa_result& res = local[k];
        res.total.add(t);
        res.by_class[ci].add(t);
        std::size_t& kept = t.disagreements ? dis_kept[k] : ties_kept[k];
        if ((t.disagreements || t.ties) && kept++ < st.examples)
          res.examples.push_back({i, q.cls, t.disagreements != 0,
                                  std::string(name(q.cls)) + " query " + std::to_string(i) + ": " +
                                      what + " for " + detail::describe_ray(r)});
      }
    }
    std::lock_guard<std::mutex> lock(m);
    for (std::size_t k = 0; k < rsas.size(); ++k) {
      rep.rsas[k].total.add(local[k].total);
      for (std::size_t c = 0; c < adversarial_class_count; ++c)
        rep.rsas[k].by_class[c].add(local[k].by_class[c]);
      rep.rsas[k].examples.insert(rep.rsas[k].examples.end(), local[k].examples.begin(),
                                  local[k].examples.end());
    }
  });
  rep.seconds = w.seconds();
  // The first few disagreements and ties by query number, whatever the thread count.
  for (adversarial_rsa_result& res : rep.rsas) {
    std::sort(res.examples.begin(), res.examples.end(),
              [](const adversarial_example& a, const adversarial_example& b) {
                if (a.disagreement != b.disagreement) return a.disagreement;
                return a.index < b.index;
              });
    std::vector<adversarial_example> kept;
    std::size_t dis = 0, ties = 0;
    for (adversarial_example& e : res.examples)
      if (e.disagreement ? dis++ < st.examples : ties++ < st.examples) kept.push_back(std::move(e));
    res.examples = std::move(kept);
  }
  return rep;
}

/// The table of one or more reports: a row per scene and RSA (queries, agreements, ties,
/// invalid, disagreements, and the closest-hit / any-hit split of the last two), and with
/// `by_class` a row per class under each. Rendered by the toolkit's table renderer in `format`
/// ("text", "markdown", "csv").
inline std::string adversarial_table(const std::vector<adversarial_report>& reps, bool by_class,
                                     const std::string& format = "markdown") {
  rayprobe::text_table g;
  g.title = "Adversarial rays against naive";
  g.header = {"scene", "RSA", "class", "queries", "agree", "ties", "invalid", "disagree",
              "ties c/a", "disagree c/a", "refused", "tol"};
  g.latex_header = g.header;
  g.csv_header = {"scene", "rsa", "class", "queries", "agreements", "ties", "invalid",
                  "disagreements", "closest_ties", "any_ties", "closest_disagreements",
                  "any_disagreements", "refused", "tolerance"};
  g.left = {true, true, true, false, false, false, false, false, false, false, false, false};
  auto row = [&](const adversarial_report& rep, const adversarial_rsa_result& res,
                 const std::string& cls, const adversarial_tally& t) {
    char tol[32];
    std::snprintf(tol, sizeof tol, "%g", res.tolerance);
    g.rows.push_back({rep.scene, res.name, cls, std::to_string(t.queries),
                      std::to_string(t.agreements), std::to_string(t.ties),
                      std::to_string(t.invalid), std::to_string(t.disagreements),
                      std::to_string(t.closest_ties) + "/" + std::to_string(t.any_ties),
                      std::to_string(t.closest_disagreements) + "/" +
                          std::to_string(t.any_disagreements),
                      std::to_string(t.refused), tol});
    g.csv_rows.push_back({rep.scene, res.name, cls, std::to_string(t.queries),
                          std::to_string(t.agreements), std::to_string(t.ties),
                          std::to_string(t.invalid), std::to_string(t.disagreements),
                          std::to_string(t.closest_ties), std::to_string(t.any_ties),
                          std::to_string(t.closest_disagreements),
                          std::to_string(t.any_disagreements), std::to_string(t.refused),
                          tol});
  };
  for (const adversarial_report& rep : reps)
    for (const adversarial_rsa_result& res : rep.rsas) {
      if (by_class && !g.rows.empty()) g.rule_before.push_back(g.rows.size());
      row(rep, res, "all", res.total);
      if (by_class)
        for (adversarial_class c : rep.classes)
          row(rep, res, name(c), res.by_class[static_cast<std::size_t>(c)]);
    }
  g.footnotes.push_back(
      "agree: same object as naive or both miss (closest), both occluded or neither (any-hit); "
      "ties: explained by the tolerance (equal distances within it, or naive's answer for the "
      "ray moved by it); invalid: NaN/Inf/zero-direction queries answered 'no hit' or rejected "
      "by every RSA; c/a: closest-hit / any-hit answers; refused: valid queries outside the RSA's "
      "range, not asked (counted as disagreements).");
  std::ostringstream out;
  if (format == "csv")
    rayprobe::render_csv(g, out);
  else if (format == "text")
    rayprobe::render_text(g, out);
  else
    rayprobe::render_markdown(g, out);
  return out.str();
}

}  // namespace rayprobe::tp
