#pragma once
/// \file scene/validate.hpp
/// Rejects degenerate or non-finite objects before any ray test sees them.
///
/// Errors are rayprobe::parse_error with id "rayprobe.scene" and a message naming the object,
/// e.g. `[rayprobe.scene] object 17 (polygon): vertices are collinear`.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <variant>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "../probe/error.hpp"
#include "intersect_math.hpp"
#include "scene.hpp"
#include "../method/number.hpp"

namespace rayprobe::scene {

namespace detail {

/// Shortest round-trip text of a number for messages.
inline std::string num(double x) { return number::general(x, 17); }

/// True when every component is finite.
inline bool finite(const vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

/// What is wrong with the vertex list of a polygon or patch (count, finiteness, collinearity,
/// planarity); empty when nothing is.
///
/// Collinear: the vector area is at most 1e-12·D² (D = bounding-box diagonal). Non-planar: a
/// vertex lies farther than 1e-4·D + 1e-5·M from the mean plane (M = largest coordinate
/// magnitude); the second term admits coordinates printed with six significant digits, as the
/// SPD's NFF files are.
inline std::string vertices_problem(const std::vector<vec3>& v) {
  if (v.size() < 3) return std::to_string(v.size()) + " vertices, at least 3 are needed";
  if (v.size() > 0xffffffffu) return "too many vertices";
  vec3 lo(infinity), hi(-infinity);
  double magnitude = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!finite(v[i])) return "vertex " + std::to_string(i) + " is not finite";
    lo = glm::min(lo, v[i]);
    hi = glm::max(hi, v[i]);
    magnitude = std::max({magnitude, std::abs(v[i].x), std::abs(v[i].y), std::abs(v[i].z)});
  }
  const double size = glm::length(hi - lo);
  const vec3 area2 = newell_normal(v.data(), v.size());
  const double area_len = glm::length(area2);
  if (!(size > 0) || !(area_len > 1e-12 * size * size)) return "vertices are collinear";
  const vec3 n = area2 / area_len;
  vec3 mean(0);
  for (const vec3& p : v) mean += p - v[0];
  mean = v[0] + mean / static_cast<double>(v.size());
  const double tolerance = 1e-4 * size + 1e-5 * magnitude;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double off = std::abs(glm::dot(v[i] - mean, n));
    if (off > tolerance)
      return "not planar: vertex " + std::to_string(i) + " is " + num(off) +
             " off the plane (tolerance " + num(tolerance) + ")";
  }
  return {};
}

/// What is wrong with the shape, without the object prefix; empty when nothing is.
inline std::string shape_problem(const shape& s) {
  if (const auto* sp = std::get_if<sphere>(&s)) {
    if (!finite(sp->center)) return "centre is not finite";
    if (!(sp->radius > 0) || !std::isfinite(sp->radius))
      return "radius must be positive and finite, got " + num(sp->radius);
  } else if (const auto* c = std::get_if<cone>(&s)) {
    if (!finite(c->base)) return "base centre is not finite";
    if (!finite(c->apex)) return "apex centre is not finite";
    if (!std::isfinite(c->base_radius) || !std::isfinite(c->apex_radius))
      return "radius is not finite";
    if (c->base_radius < 0 || c->apex_radius < 0)
      return "negative radius (" + num(c->base_radius) + ", " + num(c->apex_radius) + ")";
    if (c->base_radius == 0 && c->apex_radius == 0) return "both radii are zero";
    const double h = glm::length(c->apex - c->base);
    if (!(h > 1e-12 * std::max(c->base_radius, c->apex_radius)) || !std::isfinite(h))
      return "base and apex coincide";
  } else if (const auto* p = std::get_if<polygon>(&s)) {
    return vertices_problem(p->vertices);
  } else if (const auto* pp = std::get_if<patch>(&s)) {
    if (pp->normals.size() != pp->vertices.size())
      return std::to_string(pp->vertices.size()) + " vertices but " +
             std::to_string(pp->normals.size()) + " normals";
    std::string why = vertices_problem(pp->vertices);
    if (!why.empty()) return why;
    for (std::size_t i = 0; i < pp->normals.size(); ++i) {
      if (!finite(pp->normals[i])) return "normal " + std::to_string(i) + " is not finite";
      if (!(glm::length(pp->normals[i]) > 0)) return "normal " + std::to_string(i) + " is zero";
    }
  }
  return {};
}

}  // namespace detail

/// What is wrong with the shape of object id, as validate() would report it (e.g. "object 17
/// (polygon): vertices are collinear"); empty when it is valid. Never throws for a bad shape, so
/// a loader can drop or repair degenerate objects instead of failing.
inline std::string diagnose(const shape& s, std::uint32_t id) {
  std::string why = detail::shape_problem(s);
  if (why.empty()) return why;
  return "object " + std::to_string(id) + " (" + name(static_cast<shape_kind>(s.index())) +
         "): " + why;
}

/// Throws parse_error naming object id when the shape is degenerate or has a non-finite number.
inline void validate(const shape& s, std::uint32_t id) {
  std::string why = diagnose(s, id);
  if (!why.empty()) RAYPROBE_THROW(rayprobe::parse_error("rayprobe.scene", std::move(why), {}));
}

/// Validates every object of the scene (ids are indices in scene::objects); throws on the first
/// bad one.
inline void validate(const scene& s) {
  for (std::size_t i = 0; i < s.objects.size(); ++i)
    validate(s.objects[i].geometry, static_cast<std::uint32_t>(i));
}

}  // namespace rayprobe::scene
