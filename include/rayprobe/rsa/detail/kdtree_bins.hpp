#pragma once
/// \file rsa/detail/kdtree_bins.hpp
/// The binned choice of a kd-tree node's split plane, for nodes too large for the exact event
/// sweep to pay (the upper levels of a large scene): each object's extent in the node is counted
/// in the bin of its lower and of its upper end on every axis ("min-max binning", Shevtsov et al.
/// 2007; Wald & Havran 2006, section 5.1), and the SAH is evaluated at the bins' boundaries. The
/// counts at a boundary are exact for an object whose ends lie in different bins and may count
/// an object on both sides when both ends share the boundary's bin; the children's real counts
/// come from the partition that follows.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "../../scene/aabb.hpp"
#include "build_memory.hpp"
#include "kdtree_node.hpp"

namespace rayprobe::rsa::detail {

/// Component k of v, read as glm::value_ptr does (glm's operator[] is a switch).
inline double kd_at(const scene::vec3& v, int k) { return (&v.x)[k]; }

/// An object's extent in a node.
struct kd_ref {
  union {
    scene::aabb box;  ///< in a union: a list sized before it is written is not filled first
  };
  std::uint32_t id;

  /// Uninitialised: a list is sized before it is written (the parallel build's partition).
  kd_ref() noexcept {}  // NOLINT: no member initialised on purpose
  kd_ref(const scene::aabb& b, std::uint32_t i) noexcept : box(b), id(i) {}
};
/// A node's objects' extents.
using kd_refs = build_vector<kd_ref>;

/// A plane chosen among bin boundaries; axis -1 when none is inside the node.
struct kd_bin_choice {
  double cost = std::numeric_limits<double>::infinity();
  double pos = 0;
  int axis = -1;
  /// The objects the bins count as not ending below the plane: about those that go right or
  /// across it (objects at a bin boundary may be counted on the other side).
  std::size_t right = 0;
};

/// The SAH cost of a split with nl and nr objects and children of relative areas pl and pr.
inline double kd_split_cost(const kd_params& p, double pl, double pr, std::size_t nl,
                            std::size_t nr) {
  const double lambda = (nl == 0 || nr == 0) ? p.eb : 1.0;
  return lambda * (p.ct + p.ci * (pl * double(nl) + pr * double(nr)));
}

/// Per axis, how many extents start (lo) and end (hi) in each bin.
struct kd_bin_counts {
  std::array<std::array<std::uint32_t, kd_bins>, 3> lo{}, hi{};
  double base[3] = {0, 0, 0}, scale[3] = {0, 0, 0};
  int bins = 0;
};

/// Sets c up for `bins` (at most kd_bins) equal bins per axis over box, every count zero.
inline void kd_start_bins(const scene::aabb& box, int bins, kd_bin_counts& c) {
  c = kd_bin_counts{};
  c.bins = std::min(bins, kd_bins);
  for (int k = 0; k < 3; ++k) {
    const double e = kd_at(box.hi, k) - kd_at(box.lo, k);
    c.base[k] = kd_at(box.lo, k);
    c.scale[k] = e > 0 ? double(c.bins) / e : 0.0;
  }
}

/// Adds the extents [first, last) to c's counts (set up by kd_start_bins).
inline void kd_count_bins(const kd_ref* first, const kd_ref* last, kd_bin_counts& c) {
  const double top = double(c.bins - 1);
  // The bins' bases and scales in locals, and the clamps as selects (maxsd, minsd): with
  // std::min and std::max of members the compiler branched and went through memory.
  const double base[3] = {c.base[0], c.base[1], c.base[2]};
  const double scale[3] = {c.scale[0], c.scale[1], c.scale[2]};
  auto bin = [&](double x, int k) {
    double f = (x - base[k]) * scale[k];
    f = f > 0.0 ? f : 0.0;
    f = f < top ? f : top;
    return static_cast<std::size_t>(f);
  };
  for (const kd_ref* r = first; r != last; ++r) {
    const double* lo = &r->box.lo.x;  // as glm::value_ptr
    const double* hi = &r->box.hi.x;
    for (int k = 0; k < 3; ++k) {
      ++c.lo[static_cast<std::size_t>(k)][bin(lo[k], k)];
      ++c.hi[static_cast<std::size_t>(k)][bin(hi[k], k)];
    }
  }
}

/// Adds the counts of b to a's (the same bins: from one kd_start_bins).
inline void kd_add_bins(kd_bin_counts& a, const kd_bin_counts& b) {
  for (std::size_t k = 0; k < 3; ++k)
    for (std::size_t i = 0; i < static_cast<std::size_t>(kd_bins); ++i) {
      a.lo[k][i] += b.lo[k][i];
      a.hi[k][i] += b.hi[k][i];
    }
}

/// The cheapest of the planes at the boundaries of c's bins (counted over the node box) for a
/// node of n objects.
inline kd_bin_choice kd_best_bin(const kd_bin_counts& c, const scene::aabb& box,
                                 const kd_params& p, std::size_t n) {
  kd_bin_choice best;
  const scene::vec3 ext = box.extent();
  const double inv_sa = 1.0 / box.surface_area();
  for (int k = 0; k < 3; ++k) {
    if (!(kd_at(ext, k) > 0)) continue;
    const auto& lo = c.lo[static_cast<std::size_t>(k)];
    const auto& hi = c.hi[static_cast<std::size_t>(k)];
    const double a = kd_at(ext, (k + 1) % 3), b = kd_at(ext, (k + 2) % 3);
    const double blo = kd_at(box.lo, k), bhi = kd_at(box.hi, k);
    const double ab = a * b, apb = a + b;
    std::size_t nl = 0, ended = 0;
    for (int i = 1; i < c.bins; ++i) {
      nl += lo[static_cast<std::size_t>(i - 1)];
      ended += hi[static_cast<std::size_t>(i - 1)];
      const double pos = c.base[k] + double(i) / c.scale[k];
      if (!(pos > blo && pos < bhi)) continue;
      const double pl = 2.0 * (ab + (pos - blo) * apb) * inv_sa;
      const double pr = 2.0 * (ab + (bhi - pos) * apb) * inv_sa;
      const double cost = kd_split_cost(p, pl, pr, nl, n - ended);
      if (cost < best.cost) {
        best.cost = cost;
        best.pos = pos;
        best.axis = k;
        best.right = n - ended;
      }
    }
  }
  return best;
}

}  // namespace rayprobe::rsa::detail
