#pragma once
/// \file rsa/bvh_wide_node.hpp
/// The 4-wide BVH's node (bvh4_node, two cache lines: the float boxes of its four children side
/// by side per axis, then their links) and its slab tests of the four boxes at once: in float
/// with SSE (hit4_float), or in double (hit4_exact) for the rays the float test cannot take.
///
/// Both tests are conservative: a box the exact double slab test meets is met, and the entry
/// distance given is at most the exact one, so a hit an exact object test finds inside a box is
/// never culled. The float test gets there by rounding: the origin is rounded past itself toward
/// the face (up for the faces a ray meets first along a positive direction, down for the others,
/// and the other way round along a negative one), so each face difference comes out on the safe
/// side before its own rounding; the reciprocal direction is scaled by 1 − 2^-21 for the near
/// faces and by 1 + 2^-21 for the far ones (above the four float roundings of a difference, a
/// reciprocal, the scaling and a product), and the entry and exit distances are moved by 2^-126
/// (above any rounding in the subnormal range). Scaling widens an entry only when it is not
/// negative, and only such entries count, because the float test takes only rays with tmin ≥ 0;
/// it widens an exit only when it is not negative, which any exit of a box the exact test meets
/// within [tmin, tmax] is. That holds while nothing overflows, which wide_ray checks per ray:
/// origin and box coordinates within ±2^60, every direction component 0 or of magnitude in
/// [2^-60, 2^60], and tmin ≥ 0; any other ray takes hit4_exact.

#include <cmath>
#include <cstdint>
#include <limits>

// RAYPROBE_BVH_SSE: test the four boxes with SSE (default where available); define it to 0 for
// the portable scalar test.
#ifndef RAYPROBE_BVH_SSE
#if defined(__SSE2__) || defined(_M_X64)
#define RAYPROBE_BVH_SSE 1
#else
#define RAYPROBE_BVH_SSE 0
#endif
#endif
#if RAYPROBE_BVH_SSE
#include <xmmintrin.h>
#endif

#include "../probe/config.hpp"
#include "../scene/ray.hpp"
#include "bvh_node.hpp"

namespace rayprobe::rsa {

/// An inner node of the 4-wide BVH. Slot k holds a child: an inner node (count 0, child the
/// index of its bvh4_node), a leaf (count ≥ 1 references from refs[child]) or nothing (an empty
/// box, lo +inf and hi -inf, which every ray misses; count 0 and child 0).
struct alignas(64) bvh4_node {
  /// box[axis][0][k]: the lo face of slot k along axis; box[axis][1][k]: its hi face.
  float box[3][2][4];
  std::uint32_t child[4];
  std::uint32_t count[4];
};
static_assert(sizeof(bvh4_node) == 128, "bvh4_node is meant to be two cache lines");

/// Makes slot k of a node empty.
inline void set_empty_slot(bvh4_node& n, int k) {
  for (int a = 0; a < 3; ++a) {
    n.box[a][0][k] = std::numeric_limits<float>::infinity();
    n.box[a][1][k] = -std::numeric_limits<float>::infinity();
  }
  n.child[k] = 0;
  n.count[k] = 0;
}

/// Stores a built binary node's box in slot k.
inline void set_slot_box(bvh4_node& n, int k, const bvh_node& b) {
  for (int a = 0; a < 3; ++a) {
    n.box[a][0][k] = b.box[a];
    n.box[a][1][k] = b.box[3 + a];
  }
}

/// The lowest slot whose bit is set in a nonzero mask of four bits.
RAYPROBE_ALWAYS_INLINE int lowest_slot(unsigned m) {
#if defined(__GNUC__) || defined(__clang__)
  return __builtin_ctz(m);
#else
  return (m & 1u) ? 0 : (m & 2u) ? 1 : (m & 4u) ? 2 : 3;
#endif
}

/// Largest magnitude of an origin or box coordinate the float test takes, and the range of
/// nonzero direction magnitudes.
inline constexpr double wide_float_limit = 0x1p60;

/// The float test's scalings of the reciprocal direction, for the near and the far faces (1 ∓
/// 2^-21 are floats, exactly), and the slack it moves its distances by.
inline constexpr float wide_shrink = 1.0f - 0x1p-21f, wide_grow = 1.0f + 0x1p-21f;
inline constexpr float wide_slack = 0x1p-126f;

/// A ray prepared for the 4-wide slab tests: for the float test, per axis the origin rounded
/// for the near faces and for the far faces and the reciprocal direction scaled for each, each
/// four times; for the exact test, origin and reciprocal in double. near[a] is the face (0 lo, 1
/// hi) the ray meets first along axis a; use_float tells whether the float test may take this ray.
struct wide_ray {
  alignas(16) float on[3][4];
  alignas(16) float of[3][4];
  alignas(16) float inv_n[3][4];  ///< for the near faces, scaled by 1 − 2^-21
  alignas(16) float inv_f[3][4];  ///< for the far faces, scaled by 1 + 2^-21
  double o[3];
  double invd[3];
  int near[3];
  bool use_float;

  /// Prepares r; boxes_fit tells whether every box coordinate lies within ±wide_float_limit.
  wide_ray(const scene::ray& r, bool boxes_fit) {
    bool fits = boxes_fit;
    for (int a = 0; a < 3; ++a) {
      const double d = r.dir[a], x = r.origin[a];
      const double inv_a = 1.0 / d;  // ±inf for a ±0 component
      const bool neg = std::signbit(inv_a);
      o[a] = x;
      invd[a] = inv_a;
      near[a] = neg;
      const double m = std::abs(d);
      fits = fits & (std::abs(x) <= wide_float_limit) &
             ((m == 0) | ((m >= 1 / wide_float_limit) & (m <= wide_float_limit)));
      // The near face's distance (face - o)·inv comes out low when o is rounded up along a
      // positive direction and down along a negative one; the far face's the other way round.
      // x ± (|x|·2^-23 + 2^-149) lies a float spacing or more beyond x, so its nearest float
      // is beyond x too.
      const double step = std::abs(x) * 0x1p-23 + 0x1p-149;
      const float up = static_cast<float>(x + step), down = static_cast<float>(x - step);
      const float fi = static_cast<float>(inv_a);
      const float n = neg ? down : up, f = neg ? up : down;
      const float fin = fi * wide_shrink, fif = fi * wide_grow;
      for (int k = 0; k < 4; ++k) {
        on[a][k] = n;
        of[a][k] = f;
        inv_n[a][k] = fin;
        inv_f[a][k] = fif;
      }
    }
    use_float = fits & (r.tmin >= 0);  // a NaN tmin takes the exact test too
  }
};

/// A float interval bound for the float test: t rounded outward (down for a lower bound, up for
/// an upper one) and clamped to ±2^125, beyond any distance the float test computes for a ray it
/// takes (which keeps infinities out of the widening).
inline float wide_lower(double t) {
  return t < -0x1p125 ? -0x1p125f : (t > 0x1p125 ? 0x1p125f : round_down(t));
}
inline float wide_upper(double t) {
  return t > 0x1p125 ? 0x1p125f : (t < -0x1p125 ? -0x1p125f : round_up(t));
}

/// Float slab test of a node's four boxes within [t0, t1] (bounds from wide_lower and
/// wide_upper, t0 ≥ 0): bit k of the result is set when slot k is met, entry[k] is its entry
/// distance (at most the exact one). An axis with a zero direction component gives ±inf or NaN
/// (the origin on a face plane) per face, as in hit_pair: the operand order of max and min skips
/// a NaN, so on the plane counts as inside.
RAYPROBE_ALWAYS_INLINE unsigned hit4_float(const bvh4_node& n, const wide_ray& r, float t0,
                                           float t1, float entry[4]) {
#if RAYPROBE_BVH_SSE
  __m128 tn = _mm_set1_ps(t0), tf = _mm_set1_ps(t1);
  for (int a = 0; a < 3; ++a) {
    const __m128 nf = _mm_load_ps(n.box[a][r.near[a]]);
    const __m128 ff = _mm_load_ps(n.box[a][1 - r.near[a]]);
    const __m128 tna = _mm_mul_ps(_mm_sub_ps(nf, _mm_load_ps(r.on[a])), _mm_load_ps(r.inv_n[a]));
    const __m128 tfa = _mm_mul_ps(_mm_sub_ps(ff, _mm_load_ps(r.of[a])), _mm_load_ps(r.inv_f[a]));
    tn = _mm_max_ps(tna, tn);  // a NaN tna gives tn
    tf = _mm_min_ps(tfa, tf);
  }
  // Widened by the scaled reciprocals already (tn ≥ t0 ≥ 0: tmin ≥ 0), then by the slack: one
  // operation each on the step's critical path. A slot missed along a zero direction component
  // has tn = +inf or tf = -inf, which stay so: a miss.
  const __m128 vs = _mm_set1_ps(wide_slack);
  tn = _mm_sub_ps(tn, vs);
  tf = _mm_add_ps(tf, vs);
  _mm_storeu_ps(entry, tn);
  return static_cast<unsigned>(_mm_movemask_ps(_mm_cmple_ps(tn, tf)));
#else
  unsigned mask = 0;
  for (int k = 0; k < 4; ++k) {
    float tn = t0, tf = t1;
    for (int a = 0; a < 3; ++a) {
      const float x = (n.box[a][r.near[a]][k] - r.on[a][k]) * r.inv_n[a][k];
      const float y = (n.box[a][1 - r.near[a]][k] - r.of[a][k]) * r.inv_f[a][k];
      tn = x > tn ? x : tn;
      tf = y < tf ? y : tf;
    }
    tn -= wide_slack;
    tf += wide_slack;
    entry[k] = tn;
    mask |= static_cast<unsigned>(tn <= tf) << k;
  }
  return mask;
#endif
}

/// Double slab test of a node's four boxes within [t0, t1], for any ray (slab_exact: hit_pair's
/// arithmetic and widening, one slot at a time).
inline unsigned hit4_exact(const bvh4_node& n, const wide_ray& r, double t0, double t1,
                           double entry[4]) {
  unsigned mask = 0;
  for (int k = 0; k < 4; ++k) {
    double nf[3], ff[3];
    for (int a = 0; a < 3; ++a) {
      nf[a] = n.box[a][r.near[a]][k];
      ff[a] = n.box[a][1 - r.near[a]][k];
    }
    mask |= static_cast<unsigned>(slab_exact(nf, ff, r.o, r.invd, t0, t1, entry[k])) << k;
  }
  return mask;
}

}  // namespace rayprobe::rsa
