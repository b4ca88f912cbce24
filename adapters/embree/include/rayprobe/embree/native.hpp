#pragma once
/// \file embree/native.hpp
/// Mode 1, Embree as a black box: the scene's polygons and patches as Embree triangles (a fan for
/// a convex polygon, ear clipping for a non-convex one), spheres as Embree sphere points, cones
/// and cylinders as user geometry calling our exact test; queries by rtcIntersect1 and
/// rtcOccluded1, each hit mapped from (geomID, primID) back to our object id.
///
/// Settings: quality (low, medium, high; default high) — the build quality of the scene and its
/// geometries; robust (0 or 1, default 1) — RTC_SCENE_FLAG_ROBUST, Embree's mode that avoids the
/// optimisations which can lose hits on edges and vertices. E.g. `embree:quality=high,robust=1`.
///
/// Answers are Embree's, in float precision: t is Embree's float distance (clamped to the ray's
/// interval); the geometric normal is the object's own (the polygon's Newell normal, the sphere's
/// radius direction at the hit), the shading normal of a patch is interpolated from its vertex
/// normals with Embree's barycentric coordinates. A shadow query learns its occluder from an
/// occlusion filter callback that accepts the first hit Embree reports. Nothing inside Embree is
/// counted: only queries and their hits (through the shooter).

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <embree3/rtcore.h>

#include <rayprobe/probe/census.hpp>
#include <rayprobe/rsa/settings.hpp>
#include <rayprobe/rsa/shooter.hpp>
#include <rayprobe/scene/prepared.hpp>
#include <rayprobe/scene/scene.hpp>

#include "detail/query.hpp"
#include "detail/triangulate.hpp"
#include "device.hpp"

namespace rayprobe::embree {

using rsa::closest_hit;
using rsa::no_object;
using scene::ray;
using scene::vec3;

/// Embree's own BVH and traversal over the scene (mode 1).
class native {
 public:
  /// Builds over the scene `s` and its prepared form `p` (the same objects, in the same order) on
  /// a new device made with Embree's configuration string `device_config`.
  native(const scene::scene& s, std::shared_ptr<const scene::prepared_scene> p,
         const rsa::settings& set = rsa::settings("embree"), const std::string& device_config = "");
  native(const native&) = delete;
  native& operator=(const native&) = delete;

  /// Closest hit by rtcIntersect1.
  template <class Counts>
  closest_hit closest(const ray& r, Counts& c) const;
  /// An occluder by rtcOccluded1, or no_object.
  template <class Counts>
  std::uint32_t occluded(const ray& r, Counts& c) const;
  /// Not observable: an empty census (see observability.hpp).
  rayprobe::census census() const { return {}; }
  /// E.g. "embree:quality=high,robust=1".
  std::string name() const { return name_; }
  /// Triangles given to Embree (polygons split into several).
  std::size_t triangles() const { return tri_object_.size(); }

 private:
  enum class geom_kind : std::uint8_t { triangles, spheres, user };
  static void occlusion_filter(const RTCFilterFunctionNArguments* a);
  /// Sorts the scene's objects into Embree's geometries: triangles (polygons and patches split),
  /// sphere points and user primitives (cones); the float vertex data goes to `tri_vertices` and
  /// `sphere_points`.
  void sort_objects(const scene::scene& s, std::vector<float>& tri_vertices,
                    std::vector<float>& sphere_points);
  void add_polygon(std::uint32_t id, const std::vector<vec3>& v, const std::vector<vec3>* normals,
                   std::vector<float>& tri_vertices);
  /// Commits geometry g at build quality q and attaches it to the scene as kind k.
  void attach(RTCGeometry g, geom_kind k, RTCBuildQuality q);
  void attach_triangles(const std::vector<float>& tri_vertices, RTCBuildQuality q);
  void attach_spheres(const std::vector<float>& sphere_points, RTCBuildQuality q);
  void attach_user(RTCBuildQuality q);
  std::uint32_t object_of(unsigned geom, unsigned prim) const {
    switch (geom_of_[geom]) {
      case geom_kind::triangles:
        return tri_object_[prim];
      case geom_kind::spheres:
        return sphere_object_[prim];
      default:
        return user_object_[prim];
    }
  }

  std::shared_ptr<const scene::prepared_scene> prepared_;
  device device_;
  scene_handle scene_;
  std::string name_;
  std::vector<geom_kind> geom_of_;             // by geomID
  std::vector<std::uint32_t> tri_object_;      // triangle → object
  std::vector<std::uint32_t> tri_shading_;     // triangle → its first vertex normal, or no_object
  std::vector<vec3> shading_;                  // vertex normals of patch triangles, three each
  std::vector<std::uint32_t> sphere_object_;   // sphere point → object
  std::vector<std::uint32_t> user_object_;     // user primitive → object
  std::vector<vec3> normal_;                   // object → geometric normal (polygons, patches)
  std::vector<std::array<double, 4>> sphere_;  // object → centre and radius (spheres)
  detail::user_primitives user_;
  detail::ray_frame frame_;  ///< how queries are converted (detail::to_embree)
};

inline native::native(const scene::scene& s, std::shared_ptr<const scene::prepared_scene> p,
                      const rsa::settings& set, const std::string& device_config)
    : prepared_(std::move(p)), device_(device_config) {
  if (!prepared_) RAYPROBE_THROW(usage_error("rayprobe.embree", "embree: no prepared scene given"));
  if (prepared_->size() != s.objects.size())
    RAYPROBE_THROW(usage_error(
        "rayprobe.embree", "embree: the prepared scene has " + std::to_string(prepared_->size()) +
                               " objects, the scene " + std::to_string(s.objects.size())));
  const std::string quality = set.get_choice("quality", {"low", "medium", "high"}, "high");
  const bool robust = set.get_int("robust", 1, 0, 1) != 0;
  set.check_unused();
  name_ = set.canonical("embree");
  frame_ = detail::make_frame(*prepared_);

  std::vector<float> tri_vertices, sphere_points;
  sort_objects(s, tri_vertices, sphere_points);
  const RTCBuildQuality q = build_quality(quality);
  scene_ = new_scene(device_, q, robust);
  if (!tri_object_.empty()) attach_triangles(tri_vertices, q);
  if (!sphere_object_.empty()) attach_spheres(sphere_points, q);
  if (!user_object_.empty()) attach_user(q);
  rtcCommitScene(scene_.get());
  device_.check("rtcCommitScene");
}

inline void native::sort_objects(const scene::scene& s, std::vector<float>& tri_vertices,
                                 std::vector<float>& sphere_points) {
  const std::size_t n = s.objects.size();
  normal_.assign(n, vec3(0, 0, 1));
  sphere_.assign(n, {0, 0, 0, 1});
  for (std::uint32_t id = 0; id < n; ++id) {
    const scene::shape& g = s.objects[id].geometry;
    if (const auto* sp = std::get_if<scene::sphere>(&g)) {
      sphere_object_.push_back(id);
      sphere_[id] = {sp->center.x, sp->center.y, sp->center.z, sp->radius};
      for (double x : {sp->center.x, sp->center.y, sp->center.z, sp->radius})
        sphere_points.push_back(static_cast<float>(x));
    } else if (std::get_if<scene::cone>(&g)) {
      user_object_.push_back(id);
    } else if (const auto* poly = std::get_if<scene::polygon>(&g)) {
      add_polygon(id, poly->vertices, nullptr, tri_vertices);
    } else if (const auto* pp = std::get_if<scene::patch>(&g)) {
      add_polygon(id, pp->vertices, &pp->normals, tri_vertices);
    }
  }
}

inline void native::add_polygon(std::uint32_t id, const std::vector<vec3>& v,
                                const std::vector<vec3>* normals,
                                std::vector<float>& tri_vertices) {
  const vec3 nn = detail::newell(v);
  const double len = glm::length(nn);
  normal_[id] = len > 0 ? nn / len : vec3(0, 0, 1);
  for (const auto& t : detail::triangulate(v)) {
    tri_object_.push_back(id);
    for (std::uint32_t k : t)
      for (int a = 0; a < 3; ++a) tri_vertices.push_back(static_cast<float>(v[k][a]));
    if (normals) {
      tri_shading_.push_back(static_cast<std::uint32_t>(shading_.size()));
      for (std::uint32_t k : t) {
        const vec3 m = (*normals)[k];
        const double l = glm::length(m);
        shading_.push_back(l > 0 ? m / l : normal_[id]);
      }
    } else {
      tri_shading_.push_back(no_object);
    }
  }
}

inline void native::attach(RTCGeometry g, geom_kind k, RTCBuildQuality q) {
  rtcSetGeometryBuildQuality(g, q);
  rtcCommitGeometry(g);
  const unsigned id = rtcAttachGeometry(scene_.get(), g);
  rtcReleaseGeometry(g);  // the scene keeps it
  device_.check("rtcAttachGeometry");
  if (geom_of_.size() <= id) geom_of_.resize(id + 1);
  geom_of_[id] = k;
}

inline void native::attach_triangles(const std::vector<float>& tri_vertices, RTCBuildQuality q) {
  const std::size_t m = tri_object_.size();
  RTCGeometry g = new_geometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE, "triangle");
  auto* vb = static_cast<float*>(new_buffer(device_, g, RTC_BUFFER_TYPE_VERTEX, RTC_FORMAT_FLOAT3,
                                            3 * sizeof(float), 3 * m, "triangle"));
  auto* ib = static_cast<unsigned*>(new_buffer(device_, g, RTC_BUFFER_TYPE_INDEX, RTC_FORMAT_UINT3,
                                               3 * sizeof(unsigned), m, "triangle"));
  std::copy(tri_vertices.begin(), tri_vertices.end(), vb);
  for (std::size_t i = 0; i < 3 * m; ++i) ib[i] = static_cast<unsigned>(i);
  rtcSetGeometryOccludedFilterFunction(g, &native::occlusion_filter);
  rtcSetGeometryUserData(g, this);
  attach(g, geom_kind::triangles, q);
}

inline void native::attach_spheres(const std::vector<float>& sphere_points, RTCBuildQuality q) {
  const std::size_t m = sphere_object_.size();
  RTCGeometry g = new_geometry(device_, RTC_GEOMETRY_TYPE_SPHERE_POINT, "sphere point");
  auto* vb = static_cast<float*>(new_buffer(device_, g, RTC_BUFFER_TYPE_VERTEX, RTC_FORMAT_FLOAT4,
                                            4 * sizeof(float), m, "sphere point"));
  std::copy(sphere_points.begin(), sphere_points.end(), vb);
  rtcSetGeometryOccludedFilterFunction(g, &native::occlusion_filter);
  rtcSetGeometryUserData(g, this);
  attach(g, geom_kind::spheres, q);
}

inline void native::attach_user(RTCBuildQuality q) {
  user_.scene = prepared_.get();
  user_.ids = user_object_.data();
  user_.pad = detail::user_padding(*prepared_);
  RTCGeometry g = new_geometry(device_, RTC_GEOMETRY_TYPE_USER, "user");
  rtcSetGeometryUserPrimitiveCount(g, static_cast<unsigned>(user_object_.size()));
  rtcSetGeometryUserData(g, &user_);
  rtcSetGeometryBoundsFunction(g, &detail::user_bounds, nullptr);
  rtcSetGeometryIntersectFunction(g, &detail::user_intersect);
  rtcSetGeometryOccludedFunction(g, &detail::user_occluded);
  attach(g, geom_kind::user, q);
}

inline void native::occlusion_filter(const RTCFilterFunctionNArguments* a) {
  if (!a->valid[0]) return;
  const auto& self = *static_cast<const native*>(a->geometryUserPtr);
  detail::query_context& q = detail::context_of(a->context);
  q.any = self.object_of(RTCHitN_geomID(a->hit, a->N, 0), RTCHitN_primID(a->hit, a->N, 0));
}

template <class Counts>
closest_hit native::closest(const ray& r, Counts&) const {
  if (detail::unusable(r)) return {};
  const detail::embree_ray er = detail::to_embree(r, frame_);
  if (er.none) return {};
  detail::query_context q;
  rtcInitIntersectContext(&q.embree);
  q.r = &r;
  q.map = er.map;
  RTCRayHit rh;
  rh.ray = er.ray;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_.get(), &q.embree, &rh);
  const unsigned geom = rh.hit.geomID;
  if (geom == RTC_INVALID_GEOMETRY_ID) return {};
  const geom_kind k = geom_of_[geom];
  if (k == geom_kind::user) return q.best;  // our exact hit, kept by the callback
  closest_hit h;
  h.id = object_of(geom, rh.hit.primID);
  h.hit.t = std::min(std::max(q.map.ray_t(rh.ray.tfar), r.tmin), r.tmax);
  // A coarse ray's user hits do not shorten Embree's ray: the nearer of the two answers.
  if (q.best.found() && q.best.hit.t < h.hit.t) return q.best;
  if (k == geom_kind::spheres) {
    const auto& c = sphere_[h.id];
    const vec3 n = (r.at(h.hit.t) - vec3(c[0], c[1], c[2])) / c[3];
    const double l = glm::length(n);
    h.hit.geometric_normal = h.hit.shading_normal = l > 0 ? n / l : vec3(0, 0, 1);
  } else {
    h.hit.geometric_normal = h.hit.shading_normal = normal_[h.id];
    const std::uint32_t sh = tri_shading_[rh.hit.primID];
    if (sh != no_object) {
      const double u = rh.hit.u, v = rh.hit.v;
      const vec3 m = (1 - u - v) * shading_[sh] + u * shading_[sh + 1] + v * shading_[sh + 2];
      const double l = glm::length(m);
      if (l > 0) h.hit.shading_normal = m / l;
    }
  }
  return h;
}

template <class Counts>
std::uint32_t native::occluded(const ray& r, Counts&) const {
  if (detail::unusable(r)) return no_object;
  const detail::embree_ray er = detail::to_embree(r, frame_);
  if (er.none) return no_object;
  detail::query_context q;
  rtcInitIntersectContext(&q.embree);
  q.r = &r;
  RTCRay e = er.ray;
  rtcOccluded1(scene_.get(), &q.embree, &e);
  if (e.tfar != -std::numeric_limits<float>::infinity()) return no_object;
  if (q.any == no_object)
    RAYPROBE_THROW(rayprobe::error("rayprobe.embree",
                                   "rtcOccluded1 reported an occlusion without naming a hit"));
  return q.any;
}

}  // namespace rayprobe::embree
