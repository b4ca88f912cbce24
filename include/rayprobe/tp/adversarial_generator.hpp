#pragma once
/// \file tp/adversarial_generator.hpp
/// Adversarial rays: the classes of hard queries and a seeded generator of them per scene
/// (docs/adversarial.md).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "../scene/prepared.hpp"
#include "../scene/scene.hpp"
#include "detail/adversarial_geometry.hpp"
#include "detail/adversarial_rays.hpp"

namespace rayprobe::tp {

/// The classes of adversarial queries.
enum class adversarial_class : std::uint8_t {
  axis,            ///< axis-parallel directions with +0.0 / -0.0 components
  edge,            ///< through a point of an edge shared by two faces
  along_edge,      ///< along a shared edge, in its faces' planes
  vertex,          ///< through (or from) a vertex shared by two faces
  graze_sphere,    ///< tangent to a sphere
  graze_cone,      ///< tangent to a cone or cylinder, or along its ruling
  on_surface,      ///< origin on a surface
  on_plane,        ///< origin on a grid cell plane or a kd-tree split candidate
  inside,          ///< origin inside an object
  long_interval,   ///< [tmin, tmax] from -inf or far below 0 to +inf or far beyond the scene
  short_interval,  ///< [tmin, tmax] around a hit, down to a single point or empty
  huge,            ///< origins far away, directions of huge magnitude
  tiny,            ///< tiny and subnormal directions and coordinates
  invalid,         ///< NaN / Inf components, a zero direction, a NaN bound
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
           c == adversarial_class::vertex) &&
          !faces)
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
      case C::axis:
        q.ray = detail::ray_axis(c, g);
        break;
      case C::edge:
        q.ray = detail::ray_edge(c, g);
        break;
      case C::along_edge:
        q.ray = detail::ray_along_edge(c, g);
        break;
      case C::vertex:
        q.ray = detail::ray_vertex(c, g);
        break;
      case C::graze_sphere:
        q.ray = detail::ray_graze_sphere(c, g);
        break;
      case C::graze_cone:
        q.ray = detail::ray_graze_cone(c, g);
        break;
      case C::on_surface:
        q.ray = detail::ray_on_surface(c, g);
        break;
      case C::on_plane:
        q.ray = detail::ray_on_plane(c, g);
        break;
      case C::inside:
        q.ray = detail::ray_inside(c, g);
        break;
      case C::long_interval:
        q.ray = detail::ray_long(c, g);
        break;
      case C::short_interval:
        q.ray = detail::ray_short(c, g);
        break;
      case C::huge:
        q.ray = detail::ray_huge(c, g);
        break;
      case C::tiny:
        q.ray = detail::ray_tiny(c, g);
        break;
      case C::invalid:
        q.ray = detail::ray_invalid(c, g);
        break;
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

}  // namespace rayprobe::tp
