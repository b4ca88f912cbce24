#pragma once
/// \file tp/detail/adversarial_geometry.hpp
/// What the adversarial-ray generator reads off a scene once: spheres, cones, polygon faces,
/// the edges and vertices polygons share (exact coordinate equality), and the planes a grid or a
/// kd-tree is likely to cut the scene box with.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <variant>
#include <vector>

#include "../../rsa/grid_resolution.hpp"
#include "../../scene/aabb.hpp"
#include "../../scene/prepared.hpp"
#include "../../scene/scene.hpp"

namespace rayprobe::tp::detail {

using scene::vec3;

/// A polygon or patch face: its object id and vertices.
struct adv_face {
  std::uint32_t id;
  std::vector<vec3> v;
};

/// An edge, by its two end points.
struct adv_edge {
  vec3 a, b;
};

/// The scene's features the generator draws from.
struct adv_geometry {
  scene::aabb box;                            ///< the scene box (a unit box for an empty scene)
  double diagonal = 1;                        ///< its diagonal (1 for a flat or empty box)
  std::vector<scene::sphere> spheres;         ///< every sphere
  std::vector<scene::cone> cones;             ///< every cone and cylinder
  std::vector<adv_face> faces;                ///< every polygon and patch
  std::vector<adv_edge> shared_edges;         ///< edges of two or more faces (all edges if none is)
  std::vector<vec3> shared_vertices;          ///< vertices of two or more faces (all if none is)
  std::array<std::vector<double>, 3> planes;  ///< candidate split planes per axis
  std::vector<vec3> points;          ///< a point on (or in) every object: a target to aim at
  std::vector<scene::shape> shapes;  ///< every object's shape, by id (for the distance rule)
};

/// Lexicographic order of points (for the maps of edges and vertices).
struct adv_less {
  bool operator()(const vec3& p, const vec3& q) const {
    if (p.x != q.x) return p.x < q.x;
    if (p.y != q.y) return p.y < q.y;
    return p.z < q.z;
  }
  bool operator()(const std::pair<vec3, vec3>& p, const std::pair<vec3, vec3>& q) const {
    if ((*this)(p.first, q.first)) return true;
    if ((*this)(q.first, p.first)) return false;
    return (*this)(p.second, q.second);
  }
};

/// Reads the features of `s` (prepared as `p`: same objects in the same order).
inline adv_geometry read_geometry(const scene::scene& s, const scene::prepared_scene& p) {
  adv_geometry g;
  g.box = p.scene_bounds();
  if (g.box.empty()) g.box = scene::aabb{vec3(-1), vec3(1)};
  g.diagonal = g.box.diagonal() > 0 ? g.box.diagonal() : 1.0;
  std::map<std::pair<vec3, vec3>, int, adv_less> edges;
  std::map<vec3, int, adv_less> vertices;
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const scene::shape& sh = s.objects[i].geometry;
    g.shapes.push_back(sh);
    const std::vector<vec3>* verts = nullptr;
    if (const auto* sp = std::get_if<scene::sphere>(&sh)) {
      g.spheres.push_back(*sp);
      g.points.push_back(sp->center + vec3(0, 0, sp->radius));
    } else if (const auto* c = std::get_if<scene::cone>(&sh)) {
      g.cones.push_back(*c);
      g.points.push_back(0.5 * (c->base + c->apex));
    } else if (const auto* pg = std::get_if<scene::polygon>(&sh)) {
      verts = &pg->vertices;
    } else if (const auto* pp = std::get_if<scene::patch>(&sh)) {
      verts = &pp->vertices;
    }
    if (!verts) continue;
    g.faces.push_back({static_cast<std::uint32_t>(i), *verts});
    vec3 mean(0);
    for (const vec3& v : *verts) mean += v;
    g.points.push_back(mean / double(verts->size()));
    for (std::size_t k = 0; k < verts->size(); ++k) {
      vec3 a = (*verts)[k], b = (*verts)[(k + 1) % verts->size()];
      if (adv_less{}(b, a)) std::swap(a, b);
      ++edges[{a, b}];
      ++vertices[(*verts)[k]];
    }
  }
  for (int pass = 0; pass < 2 && g.shared_edges.empty(); ++pass)
    for (const auto& e : edges)
      if (pass == 1 || e.second >= 2) g.shared_edges.push_back({e.first.first, e.first.second});
  for (int pass = 0; pass < 2 && g.shared_vertices.empty(); ++pass)
    for (const auto& v : vertices)
      if (pass == 1 || v.second >= 2) g.shared_vertices.push_back(v.first);

  // Planes: the box cut into n equal parts as a grid frame computes them (lo + k·(hi - lo)/n),
  // for several n and for the default grid's own layout (woo, D = 1), and the faces of every
  // object's box (where a kd-tree's split candidates lie).
  auto add_frame = [&](const scene::aabb& b, const std::array<std::uint32_t, 3>& n) {
    for (int a = 0; a < 3; ++a) {
      const double cell = (b.hi[a] - b.lo[a]) / n[a];
      for (std::uint32_t k = 0; k <= n[a] && k <= 256; ++k)
        g.planes[a].push_back(k >= n[a] ? b.hi[a] : b.lo[a] + k * cell);
    }
  };
  for (std::uint32_t n : {1u, 2u, 3u, 4u, 5u, 7u, 8u, 16u, 32u, 64u}) add_frame(g.box, {n, n, n});
  if (p.size() > 0) {
    const rsa::grid_layout woo =
        rsa::resolve_layout(rsa::grid_rule::woo, 1.0, p.scene_bounds(), p.size(), vec3(0));
    if (!woo.box.empty()) add_frame(woo.box, woo.n);
  }
  for (std::uint32_t id = 0; id < p.size(); ++id) {
    const scene::aabb& b = p.bounds(id);
    for (int a = 0; a < 3; ++a) {
      g.planes[a].push_back(b.lo[a]);
      g.planes[a].push_back(b.hi[a]);
    }
  }
  for (auto& v : g.planes) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  if (g.points.empty()) g.points.push_back(g.box.centroid());
  return g;
}

}  // namespace rayprobe::tp::detail
