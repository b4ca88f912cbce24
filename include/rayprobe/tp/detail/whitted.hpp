#pragma once
/// \file tp/detail/whitted.hpp
/// The ray tree of the SPD testing procedure for one work unit: Whitted ray tracing with the
/// SPD's spawning rules (docs/method.md §6), issuing every query through rsa::shooter with the
/// unit's keys in issue order: the closest-hit query of a ray, then its shadow rays (in light
/// order), then its reflection tree, then its refraction tree.

#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/geometric.hpp>

#include "../../rsa/shooter.hpp"
#include "../../scene/scene.hpp"
#include "../counts.hpp"

namespace rayprobe::tp::detail {

using scene::vec3;

/// What the tracer needs of the scene, computed once per run.
struct whitted_scene {
  const scene::scene* s = nullptr;
  std::vector<std::uint8_t> two_sided;  ///< per object: is its normal turned toward the ray
  double offset = 0;                    ///< origin offset of secondary and shadow rays
  int max_depth = 5;                    ///< ray tree depth, the primary ray is depth 1
  double light_intensity = 1;           ///< per light and ambient: sqrt(n) / (2 n)
};

/// Traces the ray trees of one work unit, counting into `counts`.
class whitted {
 public:
  whitted(const whitted_scene& ws, const rsa::shooter& shooter, std::uint32_t unit,
          ray_counts& counts)
      : ws_(ws), s_(*ws.s), shooter_(shooter), unit_(unit), counts_(counts) {}

  /// The colour seen along r, a ray of the given kind at tree depth `depth` (1 = primary).
  vec3 trace(const scene::ray& r, query_kind kind, int depth) {
    const rsa::closest_hit h = shooter_.closest(r, kind, next_key());
    counts_.count(kind, h.found());
    if (!h.found()) return s_.background;
    const scene::object& obj = s_.objects[h.id];
    const scene::material& m = s_.materials[obj.material];
    const vec3 p = r.at(h.hit.t);
    const vec3 outward = h.hit.geometric_normal;  // as the object defines it
    vec3 ng = outward;
    vec3 ns = h.hit.shading_normal;
    if (ws_.two_sided[h.id] && glm::dot(ng, r.dir) > 0) {  // turned toward the incoming ray
      ng = -ng;
      ns = -ns;
    }
    const vec3 view = -r.dir;
    const double a = ws_.light_intensity;
    vec3 c = a * m.kd * m.color;  // ambient

    for (const scene::light& l : s_.lights) {
      const vec3 to_light = l.position - p;
      const double cos_l = glm::dot(ns, to_light);
      if (!(cos_l > 0)) continue;  // the normal faces away from the light: no shadow ray
      scene::ray sr;
      sr.origin = offset(p, ng, to_light);
      const vec3 d = l.position - sr.origin;
      const double dist = glm::length(d);
      if (!(dist > 0)) continue;
      sr.dir = d / dist;
      sr.tmin = 0;
      sr.tmax = dist;
      const bool blocked = shooter_.occluded(sr, query_kind::shadow, next_key()) != rsa::no_object;
      counts_.count(query_kind::shadow, blocked);
      if (blocked) continue;
      const vec3 lc = l.has_color ? l.color : vec3(1);
      const double diffuse = cos_l / glm::length(to_light);
      c += a * lc * (m.kd * diffuse * m.color);
      if (m.ks > 0) {  // Phong highlight
        const vec3 refl_l = glm::reflect(-sr.dir, ns);
        const double rv = glm::dot(refl_l, view);
        if (rv > 0) c += a * lc * (m.ks * std::pow(rv, m.shine));
      }
    }

    if (depth >= ws_.max_depth) return c;
    if (m.ks > 0 || m.t > 0) {  // every transmitter is also a reflector
      scene::ray rr;
      rr.dir = glm::normalize(r.dir - 2.0 * glm::dot(r.dir, ns) * ns);
      rr.origin = offset(p, ng, rr.dir);
      c += m.ks * trace(rr, query_kind::reflected, depth + 1);
    }
    if (m.t > 0) {
      const bool entering = glm::dot(r.dir, outward) < 0;
      const double eta = entering ? 1.0 / m.ior : m.ior;
      const vec3 n = glm::dot(ns, r.dir) > 0 ? -ns : ns;  // against the incoming ray
      const double cos_i = -glm::dot(r.dir, n);
      const double k = 1.0 - eta * eta * (1.0 - cos_i * cos_i);
      if (k < 0) {
        ++counts_.tir;
      } else {
        scene::ray tr;
        tr.dir = glm::normalize(eta * r.dir + (eta * cos_i - std::sqrt(k)) * n);
        tr.origin = offset(p, ng, tr.dir);
        c += m.t * trace(tr, query_kind::refracted, depth + 1);
      }
    }
    return c;
  }

  /// Queries issued so far in this unit.
  std::uint32_t issued() const { return index_; }

 private:
  query_key next_key() { return query_key{unit_, index_++}; }
  /// p moved along the geometric normal to the side a ray of direction d leaves into.
  vec3 offset(const vec3& p, const vec3& ng, const vec3& d) const {
    return glm::dot(ng, d) >= 0 ? p + ws_.offset * ng : p - ws_.offset * ng;
  }

  const whitted_scene& ws_;
  const scene::scene& s_;
  const rsa::shooter& shooter_;
  std::uint32_t unit_;
  std::uint32_t index_ = 0;
  ray_counts& counts_;
};

}  // namespace rayprobe::tp::detail
