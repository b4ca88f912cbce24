#pragma once
/// \file scene/prepared.hpp
/// prepared_scene: the objects of a scene in compact per-kind arrays with precomputed data, for
/// the fast ray-object tests the reference RSAs call millions of times.
///
/// Spheres keep centre and r²; cones their axis frame and slope; triangles (three-vertex polygons
/// and patches) their vertices in lexicographic order and normal, for a watertight test; other
/// polygons their plane, dominant axis and 2D vertices, and those of many vertices their edges
/// sorted into bands of y (the crossings test walks one band; see prepared_polygon). An id maps to
/// (kind, slot) through one 32-bit word. The tests agree with the reference intersect()
/// (intersect.hpp) up to rounding, except on exact boundaries (a triangle's edges count as inside
/// here, see intersect.hpp).

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "../probe/error.hpp"
#include "aabb.hpp"
#include "detail/prepared_shapes.hpp"
#include "ray.hpp"
#include "scene.hpp"
#include "validate.hpp"

namespace rayprobe::scene {

/// A validated scene prepared for fast intersection tests by object id.
class prepared_scene {
 public:
  /// Validates the scene (validate(), throws parse_error on a degenerate object) and prepares it.
  explicit prepared_scene(const scene& s);

  /// What the tests of one ray share, made once for all of them (setup): whether the ray is
  /// finite, and the set-up of its triangle tests. The same answers as the tests without it,
  /// bit for bit.
  struct ray_setup {
    detail::triangle_ray tri;
    bool finite = false;
  };
  /// The set-up of ray r's tests, for intersect and occludes of r (whose interval may change);
  /// in a scene without triangles there is none to make for them.
  ray_setup setup(const ray& r) const {
    ray_setup rs;
    rs.finite = finite_ray(r);
    if (rs.finite && !(triangles_.empty() && patch_triangles_.empty()))
      rs.tri = detail::make_triangle_ray(r);
    return rs;
  }

  /// Number of objects; ids are [0, size()).
  std::size_t size() const { return entries_.size(); }
  /// Closest hit of object id with t in [r.tmin, r.tmax], written to out; false (out untouched)
  /// when there is none. id must be < size().
  bool intersect(std::uint32_t id, const ray& r, hit& out) const {
    return test<false>(id, r, nullptr, &out);
  }
  /// As above, with r's set-up rs (setup(r), the same origin and direction): what an RSA
  /// calls for the many tests of one query.
  RAYPROBE_ALWAYS_INLINE bool intersect(std::uint32_t id, const ray& r, const ray_setup& rs,
                                        hit& out) const {
    return test<false>(id, r, &rs, &out);
  }
  /// Whether object id has any hit with t in [r.tmin, r.tmax] (normals are not computed).
  bool occludes(std::uint32_t id, const ray& r) const {
    return test<true>(id, r, nullptr, nullptr);
  }
  /// As above, with r's set-up rs (setup(r)).
  RAYPROBE_ALWAYS_INLINE bool occludes(std::uint32_t id, const ray& r,
                                       const ray_setup& rs) const {
    return test<true>(id, r, &rs, nullptr);
  }
  /// Bounding box of object id (bounds() of its shape).
  const aabb& bounds(std::uint32_t id) const { return boxes_[id]; }
  /// Box holding every object.
  const aabb& scene_bounds() const { return scene_box_; }
  /// Kind of object id.
  shape_kind kind(std::uint32_t id) const { return kind_of(entries_[id] & 7u); }
  /// Whether object id is stored as a triangle (a three-vertex polygon or patch).
  bool is_triangle(std::uint32_t id) const {
    const std::uint32_t c = entries_[id] & 7u;
    return c == triangle_ || c == patch_triangle_;
  }

 private:
  // Storage classes; the low 3 bits of an entry, the slot in its array above them.
  static constexpr std::uint32_t sphere_ = 0, cone_ = 1, triangle_ = 2, polygon_ = 3,
                                 patch_triangle_ = 4, patch_polygon_ = 5;
  static shape_kind kind_of(std::uint32_t c) {
    switch (c) {
      case sphere_:
        return shape_kind::sphere;
      case cone_:
        return shape_kind::cone;
      case triangle_:
      case polygon_:
        return shape_kind::polygon;
      default:
        return shape_kind::patch;
    }
  }

  template <bool Any>
  RAYPROBE_ALWAYS_INLINE bool test(std::uint32_t id, const ray& r, const ray_setup* rs,
                                   hit* out) const;
  void add(const shape& g);
  void add_polygon(const std::vector<vec3>& v, const std::vector<vec3>* normals);

  std::vector<std::uint32_t> entries_;
  std::vector<aabb> boxes_;
  aabb scene_box_;
  std::vector<detail::prepared_sphere> spheres_;
  std::vector<detail::prepared_cone> cones_;
  std::vector<detail::prepared_triangle> triangles_;
  std::vector<detail::prepared_patch_triangle> patch_triangles_;
  std::vector<detail::prepared_polygon> polygons_;  // polygons and patches of more than 3 vertices
  std::vector<detail::vec2> points_;
  std::vector<vec3> normals_;
  detail::polygon_bands bands_;  // of the polygons with many vertices
};

inline prepared_scene::prepared_scene(const scene& s) {
  validate(s);
  if (s.objects.size() >= (std::size_t{1} << 29))
    RAYPROBE_THROW(rayprobe::usage_error(
        "rayprobe.scene",
        "prepared_scene holds at most 2^29 - 1 objects, got " + std::to_string(s.objects.size())));
  entries_.reserve(s.objects.size());
  boxes_.reserve(s.objects.size());
  for (const object& o : s.objects) {
    add(o.geometry);
    boxes_.push_back(rayprobe::scene::bounds(o.geometry));
    scene_box_.extend(boxes_.back());
  }
}

inline void prepared_scene::add(const shape& g) {
  auto entry = [](std::size_t slot, std::uint32_t c) {
    return static_cast<std::uint32_t>(slot << 3) | c;
  };
  if (const auto* sp = std::get_if<sphere>(&g)) {
    entries_.push_back(entry(spheres_.size(), sphere_));
    spheres_.push_back({sp->center, sp->radius * sp->radius});
  } else if (const auto* c = std::get_if<cone>(&g)) {
    entries_.push_back(entry(cones_.size(), cone_));
    const vec3 axis = c->apex - c->base;
    const double h = glm::length(axis);
    const double k = (c->apex_radius - c->base_radius) / h;
    cones_.push_back({c->base, h, axis / h, c->base_radius, k});
  } else if (const auto* p = std::get_if<polygon>(&g)) {
    if (p->vertices.size() == 3) {
      entries_.push_back(entry(triangles_.size(), triangle_));
      int order[3];
      triangles_.push_back(
          detail::make_triangle(p->vertices[0], p->vertices[1], p->vertices[2], order));
    } else {
      entries_.push_back(entry(polygons_.size(), polygon_));
      add_polygon(p->vertices, nullptr);
    }
  } else if (const auto* pp = std::get_if<patch>(&g)) {
    if (pp->vertices.size() == 3) {
      entries_.push_back(entry(patch_triangles_.size(), patch_triangle_));
      int order[3];
      detail::prepared_patch_triangle pt;
      pt.tri = detail::make_triangle(pp->vertices[0], pp->vertices[1], pp->vertices[2], order);
      pt.na = normalized_or(pp->normals[static_cast<std::size_t>(order[0])], pt.tri.normal);
      pt.nb = normalized_or(pp->normals[static_cast<std::size_t>(order[1])], pt.tri.normal);
      pt.nc = normalized_or(pp->normals[static_cast<std::size_t>(order[2])], pt.tri.normal);
      patch_triangles_.push_back(pt);
    } else {
      entries_.push_back(entry(polygons_.size(), patch_polygon_));
      add_polygon(pp->vertices, &pp->normals);
    }
  }
}

inline void prepared_scene::add_polygon(const std::vector<vec3>& v,
                                        const std::vector<vec3>* normals) {
  detail::prepared_polygon g;
  g.normal = normalized_or(newell_normal(v.data(), v.size()), vec3(0, 0, 1));
  g.offset = glm::dot(g.normal, v[0]);
  const int drop = dominant_axis(g.normal);
  g.axis0 = static_cast<std::uint8_t>(drop == 0 ? 1 : 0);
  g.axis1 = static_cast<std::uint8_t>(drop == 2 ? 1 : 2);
  g.first = static_cast<std::uint32_t>(points_.size());
  g.count = static_cast<std::uint32_t>(v.size());
  g.normal_first = static_cast<std::uint32_t>(normals_.size());
  for (const vec3& p : v) points_.emplace_back(p[g.axis0], p[g.axis1]);
  detail::add_polygon_bands(g, points_.data() + g.first, bands_);
  if (normals)
    for (const vec3& n : *normals) normals_.push_back(normalized_or(n, g.normal));
  if (points_.size() > 0xffffffffu || normals_.size() > 0xffffffffu)
    RAYPROBE_THROW(rayprobe::usage_error("rayprobe.scene", "too many polygon vertices"));
  polygons_.push_back(g);
}

// rs null: the ray's set-up is made here, the triangle's only for a triangle (a query of one
// test, as the ideal RSA's, pays for no more than it uses).
template <bool Any>
RAYPROBE_ALWAYS_INLINE bool prepared_scene::test(std::uint32_t id, const ray& r,
                                                 const ray_setup* rs, hit* out) const {
  assert(id < entries_.size());
  if (rs ? !rs->finite : !finite_ray(r)) return false;
  const std::uint32_t e = entries_[id];
  const std::uint32_t slot = e >> 3;
  switch (e & 7u) {
    case sphere_:
      return detail::sphere_test<Any>(spheres_[slot], r, out);
    case cone_:
      return detail::cone_test<Any>(cones_[slot], r, out);
    case triangle_: {
      const detail::prepared_triangle& tri = triangles_[slot];
      double t, wa, wb, wc;
      if (!detail::triangle_test(tri, r, rs ? rs->tri : detail::make_triangle_ray(r), t, wa, wb,
                                 wc))
        return false;
      if constexpr (!Any) {
        out->t = t;
        out->geometric_normal = tri.normal;
        out->shading_normal = tri.normal;
      }
      return true;
    }
    case patch_triangle_: {
      const detail::prepared_patch_triangle& pt = patch_triangles_[slot];
      double t, wa, wb, wc;
      if (!detail::triangle_test(pt.tri, r, rs ? rs->tri : detail::make_triangle_ray(r), t, wa,
                                 wb, wc))
        return false;
      if constexpr (!Any) {
        out->t = t;
        out->geometric_normal = pt.tri.normal;
        out->shading_normal = normalized_or(wa * pt.na + wb * pt.nb + wc * pt.nc, pt.tri.normal);
      }
      return true;
    }
    default: {
      const detail::prepared_polygon& g = polygons_[slot];
      double t, px, py;
      if (!detail::polygon_test(g, points_.data(), bands_, r, t, px, py)) return false;
      if constexpr (!Any) {
        out->t = t;
        out->geometric_normal = g.normal;
        out->shading_normal =
            (e & 7u) == patch_polygon_
                ? detail::fan_normal_2d(g, points_.data(), normals_.data(), px, py)
                : g.normal;
      }
      return true;
    }
  }
}

}  // namespace rayprobe::scene
