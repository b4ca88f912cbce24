#pragma once
/// \file rsa/naive.hpp
/// The naive RSA: every object tested in id order — the oracle every other RSA is checked
/// against. Its data structure is one elementary node holding all N objects.

#include <cstdint>
#include <memory>
#include <string>

#include "../probe/census.hpp"
#include "../probe/error.hpp"
#include "../scene/prepared.hpp"
#include "settings.hpp"
#include "shooter.hpp"

namespace rayprobe::rsa {

/// Tests every object in id order; each query is one step into the single elementary node.
class naive {
 public:
  /// Over a prepared scene (kept alive by the RSA); takes no settings.
  explicit naive(std::shared_ptr<const scene::prepared_scene> s, const settings& set = {})
      : keep_(std::move(s)), scene_(keep_.get()) {
    if (!scene_) RAYPROBE_THROW(usage_error("rayprobe.rsa", "naive: no prepared scene given"));
    set.check_unused();
  }

  /// Nearest hit in [r.tmin, r.tmax]; of equal distances the lower id.
  template <class Counts>
  closest_hit closest(const ray& r, Counts& c) const {
    const auto n = static_cast<std::uint32_t>(scene_->size());
    c.leaf(n);
    closest_hit best;
    ray q = r;
    const scene::prepared_scene::ray_setup rs = scene_->setup(r);
    for (std::uint32_t id = 0; id < n; ++id) {
      scene::hit h;
      const bool ok = scene_->intersect(id, q, rs, h);
      c.test(ok);
      // Ids rise, so an equal distance keeps the earlier (lower) id.
      if (ok && (!best.found() || h.t < best.hit.t)) {
        best.id = id;
        best.hit = h;
        q.tmax = h.t;
      }
    }
    return best;
  }

  /// The first object in id order that meets the ray in [r.tmin, r.tmax], or no_object.
  template <class Counts>
  std::uint32_t occluded(const ray& r, Counts& c) const {
    const auto n = static_cast<std::uint32_t>(scene_->size());
    c.leaf(n);
    const scene::prepared_scene::ray_setup rs = scene_->setup(r);
    for (std::uint32_t id = 0; id < n; ++id) {
      const bool ok = scene_->occludes(id, r, rs);
      c.test(ok);
      if (ok) return id;
    }
    return no_object;
  }

  /// NG 0, NE 1, NEE 1 only for an empty scene, NER N.
  rayprobe::census census() const {
    rayprobe::census c;
    c.add_elementary(scene_->size());
    return c;
  }
  /// "naive".
  std::string name() const { return "naive"; }
  /// The prepared scene.
  const scene::prepared_scene& scene() const { return *scene_; }

 private:
  std::shared_ptr<const scene::prepared_scene> keep_;
  const scene::prepared_scene* scene_;
};

}  // namespace rayprobe::rsa
