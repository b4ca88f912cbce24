#pragma once
/// \file tp/detail/adversarial_judge.hpp
/// The judge of one adversarial query: naive's answer, and an RSA's closest-hit and any-hit
/// answers sorted into agreement, tie or disagreement (the rules: docs/adversarial.md).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "../../rsa/naive.hpp"
#include "../../rsa/shooter.hpp"
#include "../../scene/prepared.hpp"
#include "../../scene/scene.hpp"
#include "adversarial_distance.hpp"
#include "adversarial_geometry.hpp"
#include "../../method/number.hpp"

namespace rayprobe::tp::detail {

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
  return "id " + std::to_string(h.id) + " at t=" + number::general(h.hit.t, 17);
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
    if (got.found()
            ? (real_hit(got.id, tol) || near_hit(got, dt, tol)) && all_missable(got.hit.t - dt, tol)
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
    const double m =
        std::max({std::abs(r_.origin.x), std::abs(r_.origin.y), std::abs(r_.origin.z)});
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

}  // namespace rayprobe::tp::detail
