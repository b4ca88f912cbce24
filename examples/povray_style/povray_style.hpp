#pragma once
/// \file povray_style.hpp
/// A small tracer built the way POV-Ray 3.7 is: shapes as classes with a virtual intersection
/// routine, a per-object routine that checks the object's box first, an automatic bounding box
/// hierarchy (POV-Ray's "bounding slabs": up to four children per node, a leaf per object) walked
/// with a priority queue ordered by entry distance, a per-light shadow cache tested before the
/// hierarchy, one ray per pixel centre and Whitted shading. Instrumented with the POV-Ray adapter
/// (rayprobe/povray/hooks.hpp) at the same places as the patched POV-Ray.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <queue>
#include <string>
#include <vector>

#include "rayprobe/povray/hooks.hpp"
#include "rayprobe/scene/aabb.hpp"
#include "rayprobe/scene/intersect.hpp"
#include "rayprobe/scene/scene.hpp"
#include "rayprobe/tp/image.hpp"

namespace povray_style {
// Bodies depend on RAYPROBE_ENABLE: one copy per setting (rayprobe/probe/config.hpp).
RAYPROBE_SWITCHED_BEGIN

using rayprobe::scene::vec3;
using Ray = rayprobe::scene::ray;

class Object;

/// The closest intersection found so far (POV-Ray's Intersection).
struct Intersection {
  double Depth = rayprobe::scene::infinity;  ///< distance along the ray
  const Object* object = nullptr;            ///< the top-level object hit
  vec3 normal{0, 0, 1};                      ///< geometric outward normal
  vec3 shading{0, 0, 1};                     ///< shading normal
};

/// A top-level object: a box and an intersection routine of its own.
class Object {
 public:
  Object(rayprobe::scene::aabb box, std::uint32_t material) : box_(box), material_(material) {}
  virtual ~Object() = default;
  /// The nearest intersection with t in [r.tmin, r.tmax] (POV-Ray's All_Intersections).
  virtual bool intersect(const Ray& r, rayprobe::scene::hit& h) const = 0;
  /// The bounding box.
  const rayprobe::scene::aabb& box() const { return box_; }
  /// The material index.
  std::uint32_t material() const { return material_; }
  /// The object's index in the scene (a stable order for the build).
  std::uint32_t index = 0;

 private:
  rayprobe::scene::aabb box_;
  std::uint32_t material_;
};

/// One shape kind of the scene layer as an Object.
template <class Shape>
class ShapeObject final : public Object {
 public:
  ShapeObject(const Shape& s, std::uint32_t material)
      : Object(rayprobe::scene::bounds(rayprobe::scene::shape(s)), material), shape_(s) {}
  bool intersect(const Ray& r, rayprobe::scene::hit& h) const override {
    auto x = rayprobe::scene::intersect(shape_, r);
    if (!x) return false;
    h = *x;
    return true;
  }

 private:
  Shape shape_;
};

/// Smallest depth an intersection must have (POV-Ray's MIN_ISECT_DEPTH, relative to the scene).
inline double min_isect_depth = 1e-9;

/// The per-object routine (POV-Ray's Find_Intersection): the object's box, then its own test;
/// accepts a hit closer than `closest`.
inline bool find_intersection(const Object* object, Intersection& isect, const Ray& ray,
                              double closest = rayprobe::scene::infinity) {
  RAYPROBE_POV_TEST(rp_test_, object);
  double t0, t1;
  Ray r = ray;
  r.tmin = min_isect_depth;
  r.tmax = closest;
  if (!rayprobe::scene::clip(object->box(), r, t0, t1)) return false;
  rayprobe::scene::hit h;
  if (!object->intersect(r, h) || !(h.t < closest) || h.t < min_isect_depth) return false;
  isect.Depth = h.t;
  isect.object = object;
  isect.normal = h.geometric_normal;
  isect.shading = h.shading_normal;
  RAYPROBE_POV_MET(rp_test_, h.t);
  return true;
}

/// A node of the bounding hierarchy: Entries == 0 is a leaf holding one object.
struct BBoxNode {
  rayprobe::scene::aabb box;
  std::vector<std::unique_ptr<BBoxNode>> children;  ///< Entries of them
  const Object* object = nullptr;                   ///< the leaf's object
  std::size_t Entries() const { return children.size(); }
};

/// Up to this many children per node (POV-Ray's BUNCHING_FACTOR).
inline constexpr std::size_t bunching = 4;

namespace detail {

inline std::unique_ptr<BBoxNode> leaf(const Object* o) {
  auto n = std::make_unique<BBoxNode>();
  n->box = o->box();
  n->object = o;
  return n;
}

/// Splits objects [b, e) along the longest axis of their centres at the median, into up to
/// `bunching` groups, recursively.
inline std::unique_ptr<BBoxNode> build(std::vector<const Object*>& v, std::size_t b,
                                       std::size_t e) {
  if (e - b == 1) return leaf(v[b]);
  auto n = std::make_unique<BBoxNode>();
  for (std::size_t i = b; i < e; ++i) n->box.extend(v[i]->box());
  if (e - b <= bunching) {
    for (std::size_t i = b; i < e; ++i) n->children.push_back(leaf(v[i]));
    return n;
  }
  // Four groups: split at the median along the widest axis of the centres, then each half again.
  auto split = [&](std::size_t lo, std::size_t hi) {
    rayprobe::scene::aabb c;
    for (std::size_t i = lo; i < hi; ++i) c.extend((v[i]->box().lo + v[i]->box().hi) * 0.5);
    const vec3 ext = c.extent();
    const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
    const std::size_t mid = lo + (hi - lo) / 2;
    std::nth_element(
        v.begin() + static_cast<std::ptrdiff_t>(lo), v.begin() + static_cast<std::ptrdiff_t>(mid),
        v.begin() + static_cast<std::ptrdiff_t>(hi), [axis](const Object* a, const Object* o) {
          const double ca = a->box().lo[axis] + a->box().hi[axis];
          const double co = o->box().lo[axis] + o->box().hi[axis];
          return ca < co || (ca == co && a->index < o->index);
        });
    return mid;
  };
  const std::size_t m = split(b, e);
  const std::size_t m0 = split(b, m), m1 = split(m, e);
  for (auto [lo, hi] : {std::pair{b, m0}, std::pair{m0, m}, std::pair{m, m1}, std::pair{m1, e}})
    if (hi > lo) n->children.push_back(build(v, lo, hi));
  return n;
}

}  // namespace detail

/// How queries are answered (POV-Ray's +BM): none (every object), the box hierarchy.
enum class Bounding : int { none = 0, bbox = 1 };

/// Options of a render.
struct Options {
  int width = 64, height = 64;
  int max_trace_level = 5;  ///< POV-Ray's max_trace_level
  Bounding method = Bounding::bbox;
  std::size_t bounding_threshold = 3;  ///< POV-Ray's +MB: fewer objects, no hierarchy
  bool shadow_cache = true;
};

/// A scene prepared for tracing.
class Scene {
 public:
  Scene(const rayprobe::scene::scene& s, const Options& opt) : src_(s), opt_(opt) {
    for (const auto& o : s.objects) {
      std::visit(
          [&](const auto& g) {
            using G = std::decay_t<decltype(g)>;
            owned_.push_back(std::make_unique<ShapeObject<G>>(g, o.material));
          },
          o.geometry);
      owned_.back()->index = static_cast<std::uint32_t>(objects_.size());
      objects_.push_back(owned_.back().get());
    }
    const rayprobe::scene::aabb b = rayprobe::scene::bounds(s);
    const double diag = b.empty() ? 1.0 : glm::length(b.extent());
    min_isect_depth = 1e-6 * diag;
    build();
  }

  /// The top-level objects, in id order.
  const std::vector<Object*>& objects() const { return objects_; }
  /// The root of the hierarchy (nullptr below the threshold or with Bounding::none).
  const BBoxNode* root() const { return root_.get(); }
  /// The bounding method in use (0 or 1, POV-Ray's numbering).
  int method() const { return method_; }

  /// The scene's closest-hit query (POV-Ray's Trace::FindIntersection): best.Depth is the limit
  /// on entry and the distance of the hit on return.
  bool closest(Intersection& best, const Ray& ray) const {
    RAYPROBE_POV_SHOOT(ray.origin, ray.dir, closest(best, ray), [&](const Object* o) {
      Intersection is;
      if (!find_intersection(o, is, ray) || !(is.Depth < best.Depth)) return false;
      best = is;
      return true;
    });
    if (!root_) {
      bool found = false;
      for (const Object* o : objects_) {
        Intersection is;
        if (find_intersection(o, is, ray) && is.Depth < best.Depth) {
          best = is;
          found = true;
        }
      }
      return found;
    }
    return intersect_bbox_tree(best, ray);
  }

  /// The source scene.
  const rayprobe::scene::scene& source() const { return src_; }
  /// The options.
  const Options& options() const { return opt_; }

 private:
  void build() {
    RAYPROBE_POV_BUILD(rp_build_, objects_, method_);
    method_ = static_cast<int>(opt_.method);
    if (objects_.size() < opt_.bounding_threshold) method_ = 0;
    if (method_ == 1) {
      std::vector<const Object*> v(objects_.begin(), objects_.end());
      root_ = detail::build(v, 0, v.size());
      RAYPROBE_POV_CENSUS(rayprobe::census_of_tree(
          static_cast<const BBoxNode*>(root_.get()),
          [](const BBoxNode* n) { return n->Entries() == 0; },
          [](const BBoxNode* n, auto push) {
            for (const auto& c : n->children) push(static_cast<const BBoxNode*>(c.get()));
          },
          [](const BBoxNode*) { return 1; }));
    }
  }

  /// POV-Ray's Intersect_BBox_Tree: pop the nearest node; stop when it lies beyond the best hit.
  bool intersect_bbox_tree(Intersection& best, const Ray& ray) const {
    using entry = std::pair<double, const BBoxNode*>;
    auto later = [](const entry& a, const entry& b) { return a.first > b.first; };
    std::priority_queue<entry, std::vector<entry>, decltype(later)> queue(later);
    auto enqueue = [&](const BBoxNode* n) {
      double t0, t1;
      Ray r = ray;
      r.tmax = best.Depth;
      if (rayprobe::scene::clip(n->box, r, t0, t1)) queue.emplace(t0, n);
    };
    enqueue(root_.get());
    bool found = false;
    while (!queue.empty()) {
      const auto [depth, node] = queue.top();
      queue.pop();
      if (depth > best.Depth) break;
      if (node->Entries())
        RAYPROBE_POV_STEP_GENERIC();
      else
        RAYPROBE_POV_STEP_LEAF(1);
      if (node->Entries()) {
        for (const auto& c : node->children) enqueue(c.get());
      } else {
        Intersection is;
        if (find_intersection(node->object, is, ray) && is.Depth < best.Depth) {
          best = is;
          found = true;
        }
      }
    }
    return found;
  }

  const rayprobe::scene::scene& src_;
  Options opt_;
  std::vector<std::unique_ptr<Object>> owned_;
  std::vector<Object*> objects_;
  std::unique_ptr<BBoxNode> root_;
  int method_ = 0;
};

/// Whitted tracing with POV-Ray's structure: TraceRay → closest → shading, shadow rays through a
/// per-light cache, reflection and refraction spawned where they are made.
class Tracer {
 public:
  explicit Tracer(const Scene& s) : s_(s), cache_(s.source().lights.size(), nullptr) {}

  /// Renders the image, one ray per pixel centre.
  rayprobe::tp::image render() {
    const auto& cam = s_.source().camera;
    const int w = s_.options().width, h = s_.options().height;
    rayprobe::tp::image img;
    img.width = w;
    img.height = h;
    img.rgb.assign(static_cast<std::size_t>(w) * h * 3, 0.0f);
    const vec3 fwd = glm::normalize(cam.at - cam.from);
    const vec3 right = glm::normalize(glm::cross(fwd, cam.up));
    const vec3 up = glm::cross(right, fwd);
    const double half = std::tan(cam.angle * 0.5 * 3.14159265358979323846 / 180.0);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double u = ((x + 0.5) / w * 2.0 - 1.0) * half;
        const double v = (1.0 - (y + 0.5) / h * 2.0) * half;
        Ray r;
        r.origin = cam.from;
        r.dir = glm::normalize(fwd + u * right + v * up);
        RAYPROBE_POV_SPAWN(primary);
        const vec3 c = trace(r, 1);
        float* p = img.at(x, y);
        for (int i = 0; i < 3; ++i) p[i] = static_cast<float>(std::clamp(c[i], 0.0, 1.0));
      }
    return img;
  }

 private:
  vec3 trace(const Ray& r, int level) {
    RAYPROBE_POV_TAKE_SPAWN(rp_kind_);
    if (level > s_.options().max_trace_level) return vec3(0);
    Intersection best;
    RAYPROBE_POV_NEXT_QUERY(rp_kind_, level);
    if (!s_.closest(best, r)) return s_.source().background;
    const auto& m = s_.source().materials[best.object->material()];
    const vec3 p = r.origin + best.Depth * r.dir;
    vec3 n = best.shading;
    const bool transmitting = m.t > 0;
    if (transmitting && glm::dot(n, r.dir) > 0) n = -n;
    vec3 colour(0);
    const double eps = min_isect_depth;
    for (std::size_t l = 0; l < s_.source().lights.size(); ++l) {
      const vec3 to = s_.source().lights[l].position - p;
      const double dist = glm::length(to);
      const vec3 dir = to / dist;
      if (glm::dot(n, dir) <= 0) continue;
      Ray sr;
      sr.origin = p + best.normal * (glm::dot(best.normal, dir) > 0 ? eps : -eps);
      sr.dir = dir;
      if (occluded(l, sr, dist, level)) continue;
      const double diff = m.kd * glm::dot(n, dir);
      const vec3 hv = glm::normalize(dir - r.dir);
      const double spec = m.ks > 0 ? m.ks * std::pow(std::max(0.0, glm::dot(n, hv)), m.shine) : 0.0;
      colour += s_.source().lights[l].color * (m.color * diff + vec3(spec));
    }
    if (m.ks > 0 || transmitting) {
      Ray rr;
      rr.dir = r.dir - 2.0 * glm::dot(r.dir, n) * n;
      rr.origin = p + best.normal * (glm::dot(best.normal, rr.dir) > 0 ? eps : -eps);
      RAYPROBE_POV_SPAWN(reflected);
      colour += std::max(m.ks, 0.0) * trace(rr, level + 1);
    }
    if (transmitting) {
      const bool entering = glm::dot(best.shading, r.dir) < 0;
      const double eta = entering ? 1.0 / m.ior : m.ior;
      const double c = -glm::dot(n, r.dir);
      const double k = 1.0 - eta * eta * (1.0 - c * c);
      if (k >= 0) {
        Ray tr;
        tr.dir = glm::normalize(eta * r.dir + (eta * c - std::sqrt(k)) * n);
        tr.origin = p + best.normal * (glm::dot(best.normal, tr.dir) > 0 ? eps : -eps);
        RAYPROBE_POV_SPAWN(refracted);
        colour += m.t * trace(tr, level + 1);
      }
    }
    return colour;
  }

  /// POV-Ray's TracePointLightShadowRay: the light's cached occluder first, then the scene.
  bool occluded(std::size_t light, const Ray& r, double dist, [[maybe_unused]] int level) {
    if (s_.options().shadow_cache && cache_[light]) {
      Intersection is;
      RAYPROBE_POV_ARM_TEST();
      if (find_intersection(cache_[light], is, r, dist)) {
        RAYPROBE_POV_CACHE_HIT(cache_[light], r.origin, r.dir, level, [&](const Object* o) {
          Intersection again;
          return find_intersection(o, again, r, dist);
        });
        return true;
      }
    }
    Intersection best;
    best.Depth = dist;
    RAYPROBE_POV_NEXT_QUERY(rayprobe::query_kind::shadow, level);
    if (!s_.closest(best, r)) return false;
    cache_[light] = best.object;
    return true;
  }

  const Scene& s_;
  std::vector<const Object*> cache_;
};

RAYPROBE_SWITCHED_END
}  // namespace povray_style
