#pragma once
/// \file embree/detail/triangulate.hpp
/// Triangles covering a planar polygon: a fan for a convex one, ear clipping (in the plane of the
/// polygon's dominant axes) for a non-convex one such as a gear's outline.

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include <rayprobe/scene/scene.hpp>

namespace rayprobe::embree::detail {

using scene::vec3;

/// Newell's normal of a polygon (not normalised; zero for a degenerate one).
inline vec3 newell(const std::vector<vec3>& v) {
  vec3 n(0);
  for (std::size_t i = 0, k = v.size(); i < k; ++i) {
    const vec3& a = v[i];
    const vec3& b = v[(i + 1) % k];
    n.x += (a.y - b.y) * (a.z + b.z);
    n.y += (a.z - b.z) * (a.x + b.x);
    n.z += (a.x - b.x) * (a.y + b.y);
  }
  return n;
}

/// Triangles (vertex indices, in the polygon's winding) covering the simple polygon v.
inline std::vector<std::array<std::uint32_t, 3>> triangulate(const std::vector<vec3>& v) {
  std::vector<std::array<std::uint32_t, 3>> out;
  const auto n = static_cast<std::uint32_t>(v.size());
  if (n < 3) return out;
  const vec3 nn = newell(v);
  const int drop = std::abs(nn.x) >= std::abs(nn.y) && std::abs(nn.x) >= std::abs(nn.z) ? 0
                   : std::abs(nn.y) >= std::abs(nn.z)                                   ? 1
                                                                                        : 2;
  const int a0 = drop == 0 ? 1 : 0, a1 = drop == 2 ? 1 : 2;
  // Orientation of the polygon in the (a0, a1) plane: the sign of the dropped normal component.
  const double orient = nn[drop] >= 0 ? 1.0 : -1.0;
  auto cross = [&](std::uint32_t i, std::uint32_t j, std::uint32_t k) {
    const double ux = v[j][a0] - v[i][a0], uy = v[j][a1] - v[i][a1];
    const double wx = v[k][a0] - v[i][a0], wy = v[k][a1] - v[i][a1];
    return orient * (ux * wy - uy * wx);
  };
  bool convex = true;
  for (std::uint32_t i = 0; i < n && convex; ++i) convex = cross(i, (i + 1) % n, (i + 2) % n) >= 0;
  if (convex) {
    for (std::uint32_t i = 1; i + 1 < n; ++i) out.push_back({0, i, i + 1});
    return out;
  }
  // Ear clipping: an ear is a convex corner whose triangle holds no other remaining vertex.
  std::vector<std::uint32_t> ring(n);
  for (std::uint32_t i = 0; i < n; ++i) ring[i] = i;
  auto inside = [&](std::uint32_t p, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    if (v[p] == v[a] || v[p] == v[b] || v[p] == v[c]) return false;
    return cross(a, b, p) >= 0 && cross(b, c, p) >= 0 && cross(c, a, p) >= 0;
  };
  while (ring.size() > 3) {
    const std::size_t k = ring.size();
    std::size_t ear = k;
    for (std::size_t i = 0; i < k && ear == k; ++i) {
      const std::uint32_t a = ring[(i + k - 1) % k], b = ring[i], c = ring[(i + 1) % k];
      if (cross(a, b, c) <= 0) continue;
      bool empty = true;
      for (std::size_t j = 0; j < k && empty; ++j) {
        const std::uint32_t p = ring[j];
        if (p != a && p != b && p != c && inside(p, a, b, c)) empty = false;
      }
      if (empty) ear = i;
    }
    if (ear == k) {
      // No ear (rounding, or a non-simple outline): drop a flat corner, else clip any corner.
      ear = 0;
      for (std::size_t i = 0; i < k; ++i)
        if (cross(ring[(i + k - 1) % k], ring[i], ring[(i + 1) % k]) == 0) {
          ear = i;
          break;
        }
    }
    const std::uint32_t a = ring[(ear + k - 1) % k], b = ring[ear], c = ring[(ear + 1) % k];
    if (cross(a, b, c) != 0) out.push_back({a, b, c});
    ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(ear));
  }
  out.push_back({ring[0], ring[1], ring[2]});
  return out;
}

}  // namespace rayprobe::embree::detail
