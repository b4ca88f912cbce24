#pragma once
/// \file rsa/grid_resolution.hpp
/// The resolution rules of the uniform grid: how many cells along each axis, and the box they
/// divide, from the scene box, the object count N and a density D (cells ≈ D·N).
///
/// * regular — the scene box divided with the same number of cells per unit length on every
///   axis, k = (D·N / V)^(1/3), n_i = max(1, round(e_i·k)) for the extents e_i and volume V; the
///   box is kept, so cells are only nearly cubic.
/// * woo — cubic cells, about D·N of them: with s = (V / (D·N))^(1/3), n_i = max(1,
///   round(e_i / s)), the nearest whole number (so n_x·n_y·n_z is as near D·N as whole numbers
///   per axis allow; ceil instead would only ever add cells, up to (1 + 1/n_i) per axis:
///   lattice:12, 8281 objects in a cube, got 21³ = 9261 cells, 1.12·N, where round gives 20³ =
///   8000); the cell side is then s' = max_i e_i / n_i, so that the cells cover the box, and the
///   box is grown about its centre to n_i·s' on the other axes. This is the rule of A. Woo, "Ray
///   tracing polygons using spatial subdivision", Graphics Interface '92 (cubic voxels, about as
///   many as objects), in the form that also appears as J. Cleary and G. Wyvill's λ rule; D = 1
///   is the reference setting.
/// * klimaszewski — heterogeneous cells (K. Klimaszewski and T. Sederberg, "Faster ray tracing
///   using adaptive grids", IEEE CG&A 17(1), 1997): the resolution of each axis follows the
///   object density along it. Our reading (the paper's text was not at hand): with m_i the mean
///   extent of the objects' boxes along axis i, the number of average objects that fit along the
///   axis is ρ_i = e_i / m_i, and n_i = max(1, round(ρ_i·c)) with c = (D·N / (ρ_x·ρ_y·ρ_z))^(1/3),
///   so the cells number about D·N and each axis is split in proportion to how densely objects
///   pack along it; m_i is at least 1e-3·e_i (ρ_i at most 1000). (The median instead of the mean
///   was tried: it gave more tests per query on balls, gears and tree at their paper sizes.)
///
/// A flat axis (extent at most 1e-9 of the largest) gets one cell and the rules work on the
/// other axes alone (exponent 1/2 or 1 instead of 1/3); the box is padded there so that every
/// cell has a positive size.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "../probe/error.hpp"
#include "../scene/aabb.hpp"
#include "../scene/prepared.hpp"

namespace rayprobe::rsa {

/// The resolution rules of the uniform grid (see rsa/detail/grid_resolution.hpp).
enum class grid_rule : std::uint8_t { regular, woo, klimaszewski };

/// The setting value of a rule: "regular", "woo", "klimaszewski".
inline const char* name(grid_rule r) {
  switch (r) {
    case grid_rule::regular:
      return "regular";
    case grid_rule::woo:
      return "woo";
    case grid_rule::klimaszewski:
      return "klimaszewski";
  }
  return "?";
}

/// Cells per axis and the box they divide.
struct grid_layout {
  std::array<std::uint32_t, 3> n{1, 1, 1};
  scene::aabb box;
  /// Number of cells.
  std::uint64_t cells() const { return std::uint64_t{n[0]} * n[1] * n[2]; }
};

/// Most cells a grid may have (2^27; about 0.5 GB of cell offsets).
inline constexpr std::uint64_t max_grid_cells = std::uint64_t{1} << 27;

/// Cells per axis: `x` (a count of cells) rounded to the nearest whole number, at least 1; x may
/// be NaN or huge.
inline double cells_from(double x) {
  const double r = std::round(x);
  if (!(r >= 1)) return 1;
  return std::min(r, double(max_grid_cells));
}

/// The mean extent of the objects' boxes along each axis (0 for no objects).
inline scene::vec3 typical_extent(const scene::prepared_scene& s) {
  scene::vec3 m(0);
  const std::size_t n = s.size();
  for (std::size_t id = 0; id < n; ++id) m += s.bounds(static_cast<std::uint32_t>(id)).extent();
  return n > 0 ? m / double(n) : m;
}

/// The layout the rule gives for `count` objects in `box` at density `density`;
/// `typical` is the typical extent of an object per axis (typical_extent; klimaszewski only).
inline grid_layout resolve_layout(grid_rule rule, double density, const scene::aabb& box,
                                  std::size_t count, const scene::vec3& typical) {
  grid_layout g;
  if (box.empty() || count == 0) {
    g.box = box;
    return g;
  }
  const scene::vec3 e = box.extent();
  const double largest = std::max(e.x, std::max(e.y, e.z));
  bool active[3];
  int dims = 0;
  for (int i = 0; i < 3; ++i) {
    active[i] = e[i] > 1e-9 * largest;
    dims += active[i];
  }
  g.box = box;
  // Pad flat axes (a point-like scene gets a unit box).
  const double pad = largest > 0 ? 1e-6 * largest : 0.5;
  for (int i = 0; i < 3; ++i)
    if (!active[i]) {
      g.box.lo[i] -= pad;
      g.box.hi[i] += pad;
    }
  if (dims == 0) return g;
  const double target = density * double(count);
  double measure = 1;  // volume (area, length) over the active axes
  for (int i = 0; i < 3; ++i)
    if (active[i]) measure *= e[i];
  const double exponent = 1.0 / dims;
  double n[3] = {1, 1, 1};
  switch (rule) {
    case grid_rule::regular: {
      const double k = std::pow(target / measure, exponent);
      for (int i = 0; i < 3; ++i)
        if (active[i]) n[i] = cells_from(e[i] * k);
      break;
    }
    case grid_rule::woo: {
      const double s = std::pow(measure / target, exponent);
      double side = 0;  // the cubes' side: the largest e_i / n_i, so the cells cover the box
      for (int i = 0; i < 3; ++i)
        if (active[i]) {
          n[i] = cells_from(e[i] / s);
          side = std::max(side, e[i] / n[i]);
        }
      for (int i = 0; i < 3; ++i)
        if (active[i]) {
          const double grow = 0.5 * (n[i] * side - e[i]);
          if (grow > 0) {
            g.box.lo[i] -= grow;
            g.box.hi[i] += grow;
          }
        }
      break;
    }
    case grid_rule::klimaszewski: {
      double rho[3] = {1, 1, 1}, product = 1;
      for (int i = 0; i < 3; ++i)
        if (active[i]) {
          // Objects flat along an axis count as 1e-3 of the extent thick there.
          const double m = std::max(typical[i], 1e-3 * e[i]);
          rho[i] = std::min(e[i] / m, 1e3);
          product *= rho[i];
        }
      const double c = std::pow(target / product, exponent);
      for (int i = 0; i < 3; ++i)
        if (active[i]) n[i] = cells_from(rho[i] * c);
      break;
    }
  }
  const double total = n[0] * n[1] * n[2];
  if (!(total <= double(max_grid_cells)))
    RAYPROBE_THROW(rayprobe::resource_error(
        "rayprobe.grid", "the grid would have " + std::to_string(total) + " cells (at most " +
                             std::to_string(max_grid_cells) + "); lower D"));
  for (int i = 0; i < 3; ++i) g.n[i] = static_cast<std::uint32_t>(n[i]);
  return g;
}

}  // namespace rayprobe::rsa
