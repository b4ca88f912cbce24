#pragma once
/// \file scene/fingerprint.hpp
/// A 64-bit hash of a scene's numbers (view, background, lights, materials, objects), which a
/// recording stores so that a replay over another scene is refused.
///
/// Numbers are hashed by their exact bits (−0 as +0), so any change of the data changes the hash
/// with overwhelming probability; the scene's name is not part of it.

#include <cstdint>
#include <cstring>
#include <vector>

#include "../probe/hash.hpp"
#include "scene.hpp"

namespace rayprobe::scene {

namespace detail {
/// Accumulates numbers into a 64-bit FNV-1a hash.
class scene_hasher {
 public:
  void add(double v) {
    if (v == 0.0) v = 0.0;  // −0 and +0 alike
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    h_ = rayprobe::hash::fnv1a64(&bits, sizeof bits, h_);
  }
  void add(const vec3& v) {
    add(v.x);
    add(v.y);
    add(v.z);
  }
  void add_int(std::uint64_t v) { h_ = rayprobe::hash::fnv1a64(&v, sizeof v, h_); }
  void add_points(const std::vector<vec3>& p) {
    add_int(p.size());
    for (const vec3& v : p) add(v);
  }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ull;
};
}  // namespace detail

/// The hash of the scene's numbers: equal scenes (up to the name) hash alike.
inline std::uint64_t scene_fingerprint(const scene& s) {
  detail::scene_hasher h;
  const view& v = s.camera;
  h.add(v.from);
  h.add(v.at);
  h.add(v.up);
  h.add(v.angle);
  h.add(v.hither);
  h.add_int(static_cast<std::uint64_t>(static_cast<std::int64_t>(v.width)));
  h.add_int(static_cast<std::uint64_t>(static_cast<std::int64_t>(v.height)));
  h.add(s.background);
  h.add_int(s.lights.size());
  for (const light& l : s.lights) {
    h.add(l.position);
    h.add(l.color);
    h.add_int(l.has_color ? 1 : 0);
  }
  h.add_int(s.materials.size());
  for (const material& m : s.materials) {
    h.add(m.color);
    h.add(m.kd);
    h.add(m.ks);
    h.add(m.shine);
    h.add(m.t);
    h.add(m.ior);
  }
  h.add_int(s.objects.size());
  for (const object& o : s.objects) {
    h.add_int(static_cast<std::uint64_t>(o.kind()) << 32 | o.material);
    if (const auto* sp = std::get_if<sphere>(&o.geometry)) {
      h.add(sp->center);
      h.add(sp->radius);
    } else if (const auto* c = std::get_if<cone>(&o.geometry)) {
      h.add(c->base);
      h.add(c->base_radius);
      h.add(c->apex);
      h.add(c->apex_radius);
    } else if (const auto* p = std::get_if<polygon>(&o.geometry)) {
      h.add_points(p->vertices);
    } else if (const auto* pp = std::get_if<patch>(&o.geometry)) {
      h.add_points(pp->vertices);
      h.add_points(pp->normals);
    }
  }
  return h.value();
}

}  // namespace rayprobe::scene
