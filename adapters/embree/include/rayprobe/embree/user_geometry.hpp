#pragma once
/// \file embree/user_geometry.hpp
/// Mode 2, Embree's BVH and traversal over our exact tests: every object is one primitive of an
/// Embree user geometry whose callbacks run prepared_scene's test on the double-precision ray and
/// count it. Answers are exactly those of our reference RSAs; rITM is observable, the traversal
/// (steps, nodes) is still Embree's black box.
///
/// Settings: quality (low, medium, high; default high), robust (0 or 1, default 1), as for
/// native. The boxes Embree gets are the objects' boxes grown by 1e-5 of the scene's size, so
/// that Embree's float traversal never culls a box the double ray meets (detail::user_padding).
/// Of hits at equal distance the lower id wins, as in the reference RSAs.

#include <cstdint>
#include <memory>
#include <string>

#include <embree3/rtcore.h>

#include <rayprobe/probe/census.hpp>
#include <rayprobe/rsa/settings.hpp>
#include <rayprobe/rsa/shooter.hpp>
#include <rayprobe/scene/prepared.hpp>

#include "detail/query.hpp"
#include "device.hpp"
#include "native.hpp"

namespace rayprobe::embree {

/// Embree's BVH over user geometry calling our exact tests (mode 2).
class user_geometry {
 public:
  /// Builds over the prepared scene on a new device made with `device_config`.
  explicit user_geometry(std::shared_ptr<const scene::prepared_scene> p,
                         const rsa::settings& set = rsa::settings("embree-user"),
                         const std::string& device_config = "");
  user_geometry(const user_geometry&) = delete;
  user_geometry& operator=(const user_geometry&) = delete;

  /// Closest hit by rtcIntersect1; every test is counted into c.
  template <class Counts>
  closest_hit closest(const ray& r, Counts& c) const;
  /// An occluder by rtcOccluded1, or no_object; every test is counted into c.
  template <class Counts>
  std::uint32_t occluded(const ray& r, Counts& c) const;
  /// Not observable: an empty census.
  rayprobe::census census() const { return {}; }
  /// E.g. "embree-user:quality=high,robust=1".
  std::string name() const { return name_; }

 private:
  std::shared_ptr<const scene::prepared_scene> prepared_;
  device device_;
  scene_handle scene_;
  std::string name_;
  detail::user_primitives user_;
  detail::ray_frame frame_;
};

inline user_geometry::user_geometry(std::shared_ptr<const scene::prepared_scene> p,
                                    const rsa::settings& set, const std::string& device_config)
    : prepared_(std::move(p)), device_(device_config) {
  if (!prepared_)
    RAYPROBE_THROW(usage_error("rayprobe.embree", "embree-user: no prepared scene given"));
  const std::string quality = set.get_choice("quality", {"low", "medium", "high"}, "high");
  const bool robust = set.get_int("robust", 1, 0, 1) != 0;
  set.check_unused();
  name_ = set.canonical("embree-user");
  user_.scene = prepared_.get();
  user_.pad = detail::user_padding(*prepared_);
  frame_ = detail::make_frame(*prepared_);

  const RTCBuildQuality q = build_quality(quality);
  scene_ = new_scene(device_, q, robust);
  if (prepared_->size() != 0) {
    RTCGeometry g = new_geometry(device_, RTC_GEOMETRY_TYPE_USER, "user");
    rtcSetGeometryUserPrimitiveCount(g, static_cast<unsigned>(prepared_->size()));
    rtcSetGeometryUserData(g, &user_);
    rtcSetGeometryBoundsFunction(g, &detail::user_bounds, nullptr);
    rtcSetGeometryIntersectFunction(g, &detail::user_intersect);
    rtcSetGeometryOccludedFunction(g, &detail::user_occluded);
    rtcSetGeometryBuildQuality(g, q);
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene_.get(), g);
    rtcReleaseGeometry(g);
    device_.check("rtcAttachGeometry(user)");
  }
  rtcCommitScene(scene_.get());
  device_.check("rtcCommitScene");
}

template <class Counts>
closest_hit user_geometry::closest(const ray& r, Counts& c) const {
  if (detail::unusable(r)) return {};
  const detail::embree_ray er = detail::to_embree(r, frame_);
  if (er.none) return {};
  detail::query_context q;
  rtcInitIntersectContext(&q.embree);
  q.r = &r;
  q.map = er.map;
  if constexpr (Counts::counting) q.counts = &c;
  RTCRayHit rh;
  rh.ray = er.ray;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_.get(), &q.embree, &rh);
  return q.best;
}

template <class Counts>
std::uint32_t user_geometry::occluded(const ray& r, Counts& c) const {
  if (detail::unusable(r)) return rsa::no_object;
  const detail::embree_ray er = detail::to_embree(r, frame_);
  if (er.none) return rsa::no_object;
  detail::query_context q;
  rtcInitIntersectContext(&q.embree);
  q.r = &r;
  if constexpr (Counts::counting) q.counts = &c;
  RTCRay e = er.ray;
  rtcOccluded1(scene_.get(), &q.embree, &e);
  return q.any;
}

}  // namespace rayprobe::embree
