#pragma once
/// \file tp/detail/tiles.hpp
/// The testing procedures' work units over an image: square tiles (run by tp/work_units.hpp).

#include <algorithm>
#include <cstddef>

namespace rayprobe::tp::detail {

/// A grid of columns × rows samples cut into square tiles of `size`, numbered in raster order.
struct tiling {
  int columns = 0, rows = 0, size = 16;

  int tiles_x() const { return (columns + size - 1) / size; }
  int tiles_y() const { return (rows + size - 1) / size; }
  std::size_t count() const {
    return static_cast<std::size_t>(tiles_x()) * static_cast<std::size_t>(tiles_y());
  }
  /// First column and row of tile t, and one past its last.
  void bounds(std::size_t t, int& c0, int& r0, int& c1, int& r1) const {
    c0 = static_cast<int>(t % static_cast<std::size_t>(tiles_x())) * size;
    r0 = static_cast<int>(t / static_cast<std::size_t>(tiles_x())) * size;
    c1 = std::min(c0 + size, columns);
    r1 = std::min(r0 + size, rows);
  }
};

}  // namespace rayprobe::tp::detail
