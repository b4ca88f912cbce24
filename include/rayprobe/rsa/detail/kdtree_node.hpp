#pragma once
/// \file rsa/detail/kdtree_node.hpp
/// The kd-tree's node record and its build parameters.

#include <cstddef>
#include <cstdint>

namespace rayprobe::rsa::detail {

/// A kd-tree node in 16 bytes, stored depth first (an inner node's left child follows it).
/// Inner: split plane, axis in the low 2 bits of `word`, right child's index above them.
/// Leaf: 3 in the low 2 bits, reference count above; `first` indexes the reference array.
struct kd_node {
  double split;
  std::uint32_t word;
  std::uint32_t first;

  /// Uninitialised: the tree's array is sized before the threads copy their subtrees into it
  /// (kd_builder::run), and a node is made with all three fields.
  kd_node() noexcept {}  // NOLINT: no member initialised on purpose
  constexpr kd_node(double s, std::uint32_t w, std::uint32_t f) noexcept
      : split(s), word(w), first(f) {}

  bool leaf() const { return (word & 3u) == 3u; }
  int axis() const { return static_cast<int>(word & 3u); }
  std::uint32_t right() const { return word >> 2; }
  std::uint32_t count() const { return word >> 2; }
};

/// An object's extent in a node: its box ∩ the node's (box); polygons clipped to the node, the
/// rest by box (polygons); every kind clipped to the node, spheres and cones too (perfect,
/// rsa/detail/kdtree_clip.hpp).
enum class kd_clip : std::uint8_t { box, polygons, perfect };

/// Cost model and limits of the build (Wald & Havran 2006, section 4).
struct kd_params {
  double ct = 1;                 ///< cost of a traversal step
  double ci = 1;                 ///< cost of a ray-object test
  double eb = 0.9;               ///< factor λ on the cost of a split with an empty child (≤ 1)
  int max_depth = 24;            ///< no node deeper than this becomes an inner node
  std::size_t bin_above = 1024;  ///< nodes of more objects choose their plane by binning
  kd_clip clip = kd_clip::polygons;  ///< how an object's extent in a node is found
  bool faces = true;  ///< flat objects in a splitting node's faces go into flat children
  /// Scenes of more objects build their subtrees below the binned levels on several threads.
  std::size_t parallel_above = std::size_t{1} << 15;
  /// Extents per chunk of a pass over a node's that the threads share out (at least 1); the
  /// flat objects' areas on a node's faces are summed chunk by chunk, on one thread too.
  std::size_t chunk = std::size_t{1} << 13;
};

/// Bins per axis of the binned plane choice (rsa/detail/kdtree_bins.hpp).
inline constexpr int kd_bins = 64;

/// The share of a node's face the flat objects in it must cover for the binned levels to put
/// them into a flat child whatever the cost (rsa/detail/kdtree_build.hpp).
inline constexpr double kd_face_cover = 0.9;

/// The deepest tree the traversal's fixed stack allows.
inline constexpr int kd_max_depth_limit = 60;

}  // namespace rayprobe::rsa::detail
