#pragma once
/// \file rsa/bvh_node.hpp
/// The BVH's nodes — the binary tree the build makes (bvh_node, 32 bytes) and the form the binary
/// traversal (`bvh:width=2`) reads (bvh_pair, 64 bytes: an inner node holding both children's
/// boxes) — and the ray-box slab test, in double precision on boxes stored as floats rounded
/// outward (the 4-wide tree's node and tests: bvh_wide_node.hpp).

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

// RAYPROBE_BVH_SSE2: test two boxes at once with SSE2 (default where available); define it to 0
// for the portable scalar test.
#ifndef RAYPROBE_BVH_SSE2
#if defined(__SSE2__) || defined(_M_X64)
#define RAYPROBE_BVH_SSE2 1
#else
#define RAYPROBE_BVH_SSE2 0
#endif
#endif
#if RAYPROBE_BVH_SSE2
#include <emmintrin.h>
#endif

#include "../probe/census.hpp"
#include "../probe/config.hpp"
#include "../scene/aabb.hpp"
#include "../scene/ray.hpp"

namespace rayprobe::rsa {

/// A node of the built binary tree. An inner node's children are nodes[first] and
/// nodes[first + 1]; a leaf's object ids are refs[first .. first + count).
struct bvh_node {
  float box[6];  ///< lo x, y, z, then hi x, y, z
  std::uint32_t first;
  std::uint16_t count;  ///< leaf: number of references; inner: 0
  std::uint8_t axis;    ///< inner: the split axis
  std::uint8_t leaf;    ///< 1 for a leaf
};
static_assert(sizeof(bvh_node) == 32, "bvh_node is meant to be 32 bytes");

/// An inner node as the traversal reads it: the boxes of its two children side by side, so one
/// cache line gives both, and for each child either its own bvh_pair or its leaf's references.
struct alignas(64) bvh_pair {
  /// Per axis: lo of child 0, lo of child 1, hi of child 0, hi of child 1.
  float box[3][4];
  /// Inner child: the index of its bvh_pair; leaf child: its first reference.
  std::uint32_t child[2];
  /// Leaf child: its number of references (≥ 1); inner child: 0.
  std::uint32_t count[2];
};
static_assert(sizeof(bvh_pair) == 64, "bvh_pair is meant to be one cache line");

/// The float after f toward -inf (f finite or +inf), as std::nextafter but without the call.
inline float float_below(float f) {
  if (f == 0) return -std::numeric_limits<float>::denorm_min();
  std::uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  b = f > 0 ? b - 1 : b + 1;
  std::memcpy(&f, &b, sizeof b);
  return f;
}
/// The float after f toward +inf (f finite or -inf).
inline float float_above(float f) {
  if (f == 0) return std::numeric_limits<float>::denorm_min();
  std::uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  b = f > 0 ? b + 1 : b - 1;
  std::memcpy(&f, &b, sizeof b);
  return f;
}

/// x rounded to a float not above it.
inline float round_down(double x) {
  const float f = static_cast<float>(x);
  return static_cast<double>(f) > x ? float_below(f) : f;
}
/// x rounded to a float not below it.
inline float round_up(double x) {
  const float f = static_cast<float>(x);
  return static_cast<double>(f) < x ? float_above(f) : f;
}

/// Stores box b in the node, rounded outward so that the float box holds the double one.
inline void set_box(bvh_node& n, const scene::aabb& b) {
  for (int i = 0; i < 3; ++i) {
    n.box[i] = round_down(b.lo[i]);
    n.box[3 + i] = round_up(b.hi[i]);
  }
}

/// Stores a built node's box as child k of a pair.
inline void set_child_box(bvh_pair& p, int k, const bvh_node& n) {
  for (int a = 0; a < 3; ++a) {
    p.box[a][k] = n.box[a];
    p.box[a][2 + k] = n.box[3 + a];
  }
}

/// Makes child k of a pair an empty box (lo +inf, hi -inf), which every ray misses.
inline void set_empty_child(bvh_pair& p, int k) {
  for (int a = 0; a < 3; ++a) {
    p.box[a][k] = std::numeric_limits<float>::infinity();
    p.box[a][2 + k] = -std::numeric_limits<float>::infinity();
  }
  p.child[k] = 0;
  p.count[k] = 0;
}

/// A ray prepared for slab tests: origin and reciprocal direction (each twice, for the two
/// children at once), and per axis the offset in bvh_pair::box of the faces the ray meets first
/// (0: the lo faces, 2: the hi faces).
struct box_ray {
  alignas(16) double o[3][2];
  alignas(16) double inv[3][2];
  int near[3];
  explicit box_ray(const scene::ray& r) {
    for (int a = 0; a < 3; ++a) {
      const double inv_a = 1.0 / r.dir[a];  // ±inf for a ±0 component
      o[a][0] = o[a][1] = r.origin[a];
      inv[a][0] = inv[a][1] = inv_a;
      near[a] = std::signbit(inv_a) ? 2 : 0;
    }
  }
};

/// The scalar double slab test of one box, given per axis its face met first (nf) and its other
/// face (ff), the origin and the reciprocal direction: whether it is met within [t0, t1], with
/// its entry distance in entry; the operands and widening of hit_pair.
RAYPROBE_ALWAYS_INLINE bool slab_exact(const double nf[3], const double ff[3], const double o[3],
                                       const double inv[3], double t0, double t1, double& entry) {
  constexpr double down = 1.0 - 4.0 * std::numeric_limits<double>::epsilon();
  constexpr double up = 1.0 + 4.0 * std::numeric_limits<double>::epsilon();
  double tn = t0, tf = t1;
  for (int a = 0; a < 3; ++a) {
    const double x = (nf[a] - o[a]) * inv[a];
    const double y = (ff[a] - o[a]) * inv[a];
    tn = x > tn ? x : tn;  // a NaN x gives tn
    tf = y < tf ? y : tf;
  }
  tn *= tn > 0 ? down : up;
  tf *= tf > 0 ? up : down;
  entry = tn;
  return tn <= tf;
}

/// Tests the ray against both child boxes of a pair within [t0, t1]: bit k of the result is set
/// when child k is met, and entry[k] is its entry distance.
///
/// Near and far faces come from the direction's signs, so an axis with a zero component gives
/// (face - o)·inf: ±inf when the origin is off the slab's planes (all or nothing) and NaN when it
/// lies on one, which the comparisons skip (the operand order makes max and min return the
/// running bound for a NaN): on the plane counts as inside, as in scene::clip. The interval is
/// widened by a few ulps so that a hit an exact object test finds inside the box is never lost to
/// rounding.
RAYPROBE_ALWAYS_INLINE unsigned hit_pair(const bvh_pair& p, const box_ray& r, double t0, double t1,
                                         double entry[2]) {
#if RAYPROBE_BVH_SSE2
  constexpr double down = 1.0 - 4.0 * std::numeric_limits<double>::epsilon();
  constexpr double up = 1.0 + 4.0 * std::numeric_limits<double>::epsilon();
  __m128d tn = _mm_set1_pd(t0), tf = _mm_set1_pd(t1);
  for (int a = 0; a < 3; ++a) {
    const float* f = p.box[a];
    const __m128 nf = _mm_castpd_ps(_mm_load_sd(reinterpret_cast<const double*>(f + r.near[a])));
    const __m128 ff =
        _mm_castpd_ps(_mm_load_sd(reinterpret_cast<const double*>(f + 2 - r.near[a])));
    const __m128d o = _mm_load_pd(r.o[a]);
    const __m128d inv = _mm_load_pd(r.inv[a]);
    const __m128d tna = _mm_mul_pd(_mm_sub_pd(_mm_cvtps_pd(nf), o), inv);
    const __m128d tfa = _mm_mul_pd(_mm_sub_pd(_mm_cvtps_pd(ff), o), inv);
    tn = _mm_max_pd(tna, tn);  // a NaN tna gives tn
    tf = _mm_min_pd(tfa, tf);
  }
  const __m128d zero = _mm_setzero_pd();
  const __m128d pn = _mm_cmpgt_pd(tn, zero), pf = _mm_cmpgt_pd(tf, zero);
  const __m128d vd = _mm_set1_pd(down), vu = _mm_set1_pd(up);
  tn = _mm_mul_pd(tn, _mm_or_pd(_mm_and_pd(pn, vd), _mm_andnot_pd(pn, vu)));
  tf = _mm_mul_pd(tf, _mm_or_pd(_mm_and_pd(pf, vu), _mm_andnot_pd(pf, vd)));
  _mm_storeu_pd(entry, tn);
  return static_cast<unsigned>(_mm_movemask_pd(_mm_cmple_pd(tn, tf)));
#else
  unsigned mask = 0;
  for (int k = 0; k < 2; ++k) {
    double nf[3], ff[3], o[3], inv[3];
    for (int a = 0; a < 3; ++a) {
      nf[a] = p.box[a][r.near[a] + k];
      ff[a] = p.box[a][2 - r.near[a] + k];
      o[a] = r.o[a][0];
      inv[a] = r.inv[a][0];
    }
    mask |= static_cast<unsigned>(slab_exact(nf, ff, o, inv, t0, t1, entry[k])) << k;
  }
  return mask;
#endif
}

/// The census of a BVH whose inner nodes hold K child slots (bvh_pair: K = 2, bvh4_node: 4), its
/// root being slot 0 of `root`: NG the inner nodes, one elementary node per leaf slot with its
/// references; a tree of no references (`empty`) is one empty elementary node.
template <int K, class Node, class Alloc>
rayprobe::census slot_census(const Node& root, const std::vector<Node, Alloc>& inner, bool empty) {
  rayprobe::census c;
  if (empty) {
    c.add_elementary(0);
    return c;
  }
  c.add_generic(inner.size());
  if (root.count[0] != 0) c.add_elementary(root.count[0]);
  for (const Node& n : inner)
    for (int k = 0; k < K; ++k)
      if (n.count[k] != 0) c.add_elementary(n.count[k]);
  return c;
}

}  // namespace rayprobe::rsa
