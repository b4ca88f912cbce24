#pragma once
/// \file rsa/detail/grid_cells.hpp
/// The uniform grid's cells in compact arrays: for cell c, its object ids are
/// refs[offsets[c], offsets[c + 1]), in ascending id order; and the build that fills them.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "../../probe/error.hpp"
#include "../../scene/aabb.hpp"
#include "../../scene/prepared.hpp"
#include "../grid_resolution.hpp"

namespace rayprobe::rsa::detail {

/// Cell offsets and the object index list.
struct grid_cells {
  std::vector<std::uint32_t> offsets;  ///< cells + 1 entries
  std::vector<std::uint32_t> refs;     ///< object ids, cell by cell
};

/// The geometry of a layout: cell sizes and the coordinates of the cell planes.
struct grid_frame {
  std::array<std::uint32_t, 3> n{1, 1, 1};
  scene::vec3 lo{0}, hi{0}, cell{1}, inv_cell{1};

  explicit grid_frame(const grid_layout& g) : n(g.n) {
    if (g.box.empty()) return;
    lo = g.box.lo;
    hi = g.box.hi;
    for (int i = 0; i < 3; ++i) {
      cell[i] = (hi[i] - lo[i]) / n[i];
      inv_cell[i] = 1.0 / cell[i];
    }
  }
  grid_frame() = default;
  /// Coordinate of plane k (0 ≤ k ≤ n) of axis i; plane n is exactly hi.
  double plane(int i, std::uint32_t k) const { return k >= n[i] ? hi[i] : lo[i] + k * cell[i]; }
  /// Index along axis i of the cell holding coordinate x, clamped to [0, n - 1] (NaN gives 0):
  /// the k with plane(i, k) <= x < plane(i, k + 1), exactly, so that a coordinate on plane k
  /// belongs to cell k (the cell above it; the top plane to the last cell) whatever the rounding
  /// of the division.
  std::uint32_t index(int i, double x) const {
    const double f = std::floor((x - lo[i]) * inv_cell[i]);
    if (!(f >= 0)) return 0;
    const double last = double(n[i] - 1);
    std::uint32_t k = static_cast<std::uint32_t>(f < last ? f : last);
    if (k + 1 < n[i] && x >= plane(i, k + 1))
      ++k;
    else if (k > 0 && x < plane(i, k))
      --k;
    return k;
  }
  /// Box of the cell (x, y, z).
  scene::aabb box(std::uint32_t x, std::uint32_t y, std::uint32_t z) const {
    const std::uint32_t k[3] = {x, y, z};
    scene::aabb b;
    for (int i = 0; i < 3; ++i) {
      b.lo[i] = plane(i, k[i]);
      b.hi[i] = plane(i, k[i] + 1);
    }
    return b;
  }
};

/// Fills the cells: object id goes into every cell, among those its bounding box (grown by eps)
/// covers, that `overlap(id, grown, box, upper)` accepts, with `grown` the cell's box grown by
/// `eps` on every side, `box` the cell's box and `upper` the faces of the cell on planes inside
/// the grid's box that belong to the next cell (bit 2i + 1 for the upper face of axis i, set when
/// the cell is not the last along i; see rsa/grid.hpp for the rule). An object whose grown box
/// lies in one cell is put there without a test. `overlap` may be null (bounding boxes only).
template <class Overlap>
grid_cells build_cells(const grid_frame& f, const scene::prepared_scene& s, double eps,
                       const Overlap* overlap) {
  const std::uint64_t cells = std::uint64_t{f.n[0]} * f.n[1] * f.n[2];
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;  // (cell, id)
  pairs.reserve(s.size() * 2);
  const auto count = static_cast<std::uint32_t>(s.size());
  for (std::uint32_t id = 0; id < count; ++id) {
    const scene::aabb& b = s.bounds(id);
    std::uint32_t i0[3], i1[3];
    for (int i = 0; i < 3; ++i) {
      i0[i] = f.index(i, b.lo[i] - eps);
      i1[i] = f.index(i, b.hi[i] + eps);
    }
    const bool single = i0[0] == i1[0] && i0[1] == i1[1] && i0[2] == i1[2];
    for (std::uint32_t z = i0[2]; z <= i1[2]; ++z)
      for (std::uint32_t y = i0[1]; y <= i1[1]; ++y)
        for (std::uint32_t x = i0[0]; x <= i1[0]; ++x) {
          if (!single && overlap) {
            const scene::aabb cb = f.box(x, y, z);
            scene::aabb grown = cb;
            grown.lo -= scene::vec3(eps);
            grown.hi += scene::vec3(eps);
            const unsigned upper = (x + 1 < f.n[0] ? 2u : 0u) | (y + 1 < f.n[1] ? 8u : 0u) |
                                   (z + 1 < f.n[2] ? 32u : 0u);
            if (!(*overlap)(id, grown, cb, upper)) continue;
          }
          const std::uint64_t c = (std::uint64_t{z} * f.n[1] + y) * f.n[0] + x;
          pairs.emplace_back(static_cast<std::uint32_t>(c), id);
        }
    if (pairs.size() >= std::numeric_limits<std::uint32_t>::max())
      RAYPROBE_THROW(rayprobe::resource_error(
          "rayprobe.grid", "more than 2^32 - 1 object references in the grid; lower D"));
  }
  grid_cells g;
  g.offsets.assign(cells + 1, 0u);
  for (const auto& p : pairs) ++g.offsets[p.first + 1];
  for (std::uint64_t c = 0; c < cells; ++c) g.offsets[c + 1] += g.offsets[c];
  g.refs.resize(pairs.size());
  std::vector<std::uint32_t> fill(g.offsets.begin(), g.offsets.end() - 1);
  // Ids were visited in ascending order, so each cell's list comes out sorted.
  for (const auto& p : pairs) g.refs[fill[p.first]++] = p.second;
  return g;
}

}  // namespace rayprobe::rsa::detail
