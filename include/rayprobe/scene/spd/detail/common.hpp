#pragma once
/// \file scene/spd/detail/common.hpp
/// The parts of the SPD library (def.h, libvec.c, libtx.c, libpr1.c, libpr2.c, libply.c) that the
/// generators use, ported with the library's arithmetic so that a generated scene, written as NFF,
/// prints what the SPD program prints in NFF with curved primitives (`-r 1 -c`).
///
/// Every expression keeps the operand order of the original C, and matrices keep its layout
/// (row-major, a row vector times the matrix), because a changed rounding can change a printed
/// `%g` digit or the sign of a printed zero.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "../../../probe/error.hpp"
#include "../../scene.hpp"

// The ports must not contract a*b+c into a fused multiply-add (GCC does by default when the target
// has FMA, e.g. -march=native): the rounding would differ from the SPD programs'. Generator
// headers wrap their code in these two macros; user code around them is not affected.
#if defined(__clang__)
#define RAYPROBE_SPD_STRICT_FP_BEGIN \
  _Pragma("float_control(push)") _Pragma("clang fp contract(off)")
#define RAYPROBE_SPD_STRICT_FP_END _Pragma("float_control(pop)")
#elif defined(__GNUC__)
#define RAYPROBE_SPD_STRICT_FP_BEGIN \
  _Pragma("GCC push_options") _Pragma("GCC optimize(\"fp-contract=off\")")
#define RAYPROBE_SPD_STRICT_FP_END _Pragma("GCC pop_options")
#else
#define RAYPROBE_SPD_STRICT_FP_BEGIN
#define RAYPROBE_SPD_STRICT_FP_END
#endif

RAYPROBE_SPD_STRICT_FP_BEGIN

/// The SPD library port. Its own namespace keeps it apart from other generators' helpers in
/// spd::detail; call it qualified, as `lib::normalize` for lib_normalize_vector.
namespace rayprobe::scene::spd::detail::lib {

using vec4 = glm::dvec4;  ///< SPD COORD4: a point with a radius (or weight) in w
/// SPD MATRIX: row-major, applied as a row vector times the matrix (translation in row 3).
using matrix = std::array<std::array<double, 4>, 4>;

inline constexpr double pi = 3.141592653589793;  ///< def.h PI
inline constexpr double epsilon = 1.0e-8;        ///< def.h EPSILON
inline constexpr double epsilon2 = 1.0e-6;       ///< def.h EPSILON2

/// libvec.h X_AXIS, Y_AXIS, Z_AXIS.
enum axis : int { x_axis = 0, y_axis = 1, z_axis = 2 };

// ---- def.h vector macros ---------------------------------------------------------------------

/// DOT_PRODUCT.
inline double dot3(const vec3& a, const vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
/// CROSS.
inline vec3 cross3(const vec3& a, const vec3& b) {
  return vec3(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]);
}
/// The x, y, z of a COORD4 (COPY_COORD3 from a COORD4).
inline vec3 xyz(const vec4& v) { return vec3(v[0], v[1], v[2]); }

// ---- libvec.c --------------------------------------------------------------------------------

/// lib_normalize_vector: divides v by its length when the length is positive; returns the length.
inline double normalize(vec3& v) {
  const double divisor = std::sqrt(dot3(v, v));
  if (divisor > 0.0) {
    v[0] /= divisor;
    v[1] /= divisor;
    v[2] /= divisor;
  }
  return divisor;
}

/// lib_zero_matrix.
inline matrix zero_matrix() {
  matrix m{};
  return m;
}

/// lib_create_identity_matrix.
inline matrix identity_matrix() {
  matrix m = zero_matrix();
  for (int i = 0; i < 4; ++i) m[i][i] = 1.0;
  return m;
}

/// lib_create_rotate_matrix: rotation by `angle` radians about a coordinate axis.
inline matrix rotate_matrix(axis a, double angle) {
  matrix m = zero_matrix();
  const double cosine = std::cos(angle);
  const double sine = std::sin(angle);
  switch (a) {
    case x_axis:
      m[0][0] = 1.0;
      m[1][1] = cosine;
      m[2][2] = cosine;
      m[1][2] = sine;
      m[2][1] = -sine;
      break;
    case y_axis:
      m[1][1] = 1.0;
      m[0][0] = cosine;
      m[2][2] = cosine;
      m[2][0] = sine;
      m[0][2] = -sine;
      break;
    case z_axis:
      m[2][2] = 1.0;
      m[0][0] = cosine;
      m[1][1] = cosine;
      m[0][1] = sine;
      m[1][0] = -sine;
      break;
  }
  m[3][3] = 1.0;
  return m;
}

/// lib_create_axis_rotate_matrix: rotation by `angle` radians about a unit axis.
inline matrix axis_rotate_matrix(const vec3& a, double angle) {
  const double cosine = std::cos(angle);
  const double sine = std::sin(angle);
  const double one_minus_cosine = 1.0 - cosine;
  matrix m;
  m[0][0] = a[0] * a[0] + (1.0 - a[0] * a[0]) * cosine;
  m[0][1] = a[0] * a[1] * one_minus_cosine + a[2] * sine;
  m[0][2] = a[0] * a[2] * one_minus_cosine - a[1] * sine;
  m[0][3] = 0.0;
  m[1][0] = a[0] * a[1] * one_minus_cosine - a[2] * sine;
  m[1][1] = a[1] * a[1] + (1.0 - a[1] * a[1]) * cosine;
  m[1][2] = a[1] * a[2] * one_minus_cosine + a[0] * sine;
  m[1][3] = 0.0;
  m[2][0] = a[0] * a[2] * one_minus_cosine + a[1] * sine;
  m[2][1] = a[1] * a[2] * one_minus_cosine - a[0] * sine;
  m[2][2] = a[2] * a[2] + (1.0 - a[2] * a[2]) * cosine;
  m[2][3] = 0.0;
  m[3][0] = 0.0;
  m[3][1] = 0.0;
  m[3][2] = 0.0;
  m[3][3] = 1.0;
  return m;
}

/// lib_create_translate_matrix.
inline matrix translate_matrix(const vec3& v) {
  matrix m = identity_matrix();
  m[3][0] = v[0];
  m[3][1] = v[1];
  m[3][2] = v[2];
  return m;
}

/// lib_create_scale_matrix.
inline matrix scale_matrix(const vec3& v) {
  matrix m = zero_matrix();
  m[0][0] = v[0];
  m[1][1] = v[1];
  m[2][2] = v[2];
  m[3][3] = 1.0;
  return m;
}

/// lib_matrix_multiply: a times b.
inline matrix multiply(const matrix& a, const matrix& b) {
  matrix r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      r[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j] + a[i][3] * b[3][j];
  return r;
}

/// lib_transpose_matrix.
inline matrix transpose(const matrix& m) {
  matrix r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) r[j][i] = m[i][j];
  return r;
}

/// lib_transform_vector: the direction v times the upper 3x3 of m.
inline vec3 transform_vector(const vec3& v, const matrix& m) {
  return vec3(v[0] * m[0][0] + v[1] * m[1][0] + v[2] * m[2][0],
              v[0] * m[0][1] + v[1] * m[1][1] + v[2] * m[2][1],
              v[0] * m[0][2] + v[1] * m[1][2] + v[2] * m[2][2]);
}

/// lib_transform_normal: v times the transpose of the upper 3x3 of m.
inline vec3 transform_normal(const vec3& v, const matrix& m) {
  return vec3(v[0] * m[0][0] + v[1] * m[0][1] + v[2] * m[0][2],
              v[0] * m[1][0] + v[1] * m[1][1] + v[2] * m[1][2],
              v[0] * m[2][0] + v[1] * m[2][1] + v[2] * m[2][2]);
}

/// lib_transform_point: the point v times m (rows 0-2, plus the translation row 3).
inline vec3 transform_point(const vec3& v, const matrix& m) {
  return vec3(v[0] * m[0][0] + v[1] * m[1][0] + v[2] * m[2][0] + m[3][0],
              v[0] * m[0][1] + v[1] * m[1][1] + v[2] * m[2][1] + m[3][1],
              v[0] * m[0][2] + v[1] * m[1][2] + v[2] * m[2][2] + m[3][2]);
}

/// lib_transform_coord: the 4-vector v times m.
inline vec4 transform_coord(const vec4& v, const matrix& m) {
  return vec4(v[0] * m[0][0] + v[1] * m[1][0] + v[2] * m[2][0] + v[3] * m[3][0],
              v[0] * m[0][1] + v[1] * m[1][1] + v[2] * m[2][1] + v[3] * m[3][1],
              v[0] * m[0][2] + v[1] * m[1][2] + v[2] * m[2][2] + v[3] * m[3][2],
              v[0] * m[0][3] + v[1] * m[1][3] + v[2] * m[2][3] + v[3] * m[3][3]);
}

namespace gauss {
inline constexpr long m1 = 134456;
inline constexpr long ia1 = 8121;
inline constexpr long ic1 = 28411;
}  // namespace gauss

/// lib_gauss_rand: the SPD's portable Gaussian deviate for a seed (Numerical Recipes GASDEV with
/// the library's own linear congruential generator). The C macro `RM1` is `1.0/M1` without
/// parentheses, so `ix * 2.0 * RM1` is `(ix * 2.0 * 1.0) / M1`; we keep that rounding.
inline double gauss_rand(long seed) {
  using namespace gauss;
  long ix1 = 0;
  long ix2 = seed;
  double v1 = 0.0, v2 = 0.0, r = 0.0;
  do {
    ix1 = (ic1 + ix2 * ia1) % m1;
    ix2 = (ic1 + ix1 * ia1) % m1;
    v1 = ix1 * 2.0 * 1.0 / static_cast<double>(m1) - 1.0;
    v2 = ix2 * 2.0 * 1.0 / static_cast<double>(m1) - 1.0;
    r = v1 * v1 + v2 * v2;
  } while (r >= 1.0);
  const double fac = std::sqrt(-2.0 * std::log(r) / r);
  return v1 * fac;
}

// ---- sizes -----------------------------------------------------------------------------------

/// Largest scene a generator builds, in objects (2^25); sizes beyond it are refused.
inline constexpr std::size_t max_objects = std::size_t{1} << 25;

/// Throws usage_error unless 1 <= size <= max_size (the largest size whose scene has at most
/// max_objects objects), naming the scene and the valid range.
inline void check_size(const char* scene_name, int size, int max_size) {
  if (size < 1 || size > max_size)
    RAYPROBE_THROW(usage_error(
        "rayprobe.spd", std::string(scene_name) + ": size " + std::to_string(size) +
                            " is out of range; valid sizes are 1 to " + std::to_string(max_size) +
                            " (larger ones exceed " + std::to_string(max_objects) + " objects)"));
}

// ---- libpr1.c, libpr2.c, libply.c, libtx.c: the output context --------------------------------

/// The SPD library's output state for one scene: the NFF output routines (lib_output_*) append to
/// a scene through a builder, and the transform stack of libtx.c applies to what they output.
class output {
 public:
  /// Fills s (its name is set to `name`); reserves room for `objects` objects.
  output(scene& s, std::string name, std::size_t objects = 0) : s_(s), b_(s) {
    s_.name = std::move(name);
    s_.objects.reserve(objects);
  }

  /// lib_output_background_color.
  void background(const vec3& color) { b_.set_background(color); }

  /// lib_output_viewpoint (NFF keeps everything but the aspect ratio).
  void viewpoint(const vec3& from, const vec3& at, const vec3& up, double fov_angle,
                 double /*aspect_ratio*/, double hither, int resx, int resy) {
    view v;
    v.from = from;
    v.at = at;
    v.up = up;
    v.angle = fov_angle;
    v.hither = hither;
    v.width = resx;
    v.height = resy;
    b_.set_view(v);
  }

  /// lib_output_light: a positional light (w, the intensity, is not part of NFF), moved by the
  /// current transform when one is active.
  void light(const vec4& center) {
    vec3 p = xyz(center);
    if (tx_active()) p = transform_vector(p, tx_);
    rayprobe::scene::light l;
    l.position = p;
    b_.add_light(l);
  }

  /// lib_output_color: NFF keeps colour, kd, ks, the Phong power derived from the half angle
  /// `ang` in degrees, kt and the index of refraction (ka and ks_spec are not part of NFF).
  void color(const vec3& c, double /*ka*/, double kd, double ks, double /*ks_spec*/, double ang,
             double kt, double i_of_r) {
    const double ang_radians = pi * ang / 180.0;
    double phong_pow;
    if (ang_radians <= 0.0)
      phong_pow = 100000.0;
    else if (ang_radians >= (pi / 2.0))
      phong_pow = 1.0;
    else
      phong_pow = std::log(0.5) / std::log(std::cos(ang_radians));
    material m;
    m.color = c;
    m.kd = kd;
    m.ks = ks;
    m.shine = phong_pow;
    m.t = kt;
    m.ior = i_of_r;
    b_.set_material(m);
  }

  /// lib_output_sphere with OUTPUT_CURVES: centre and radius (w), moved by the current transform
  /// (radius scaled by its x scale factor: the library assumes uniform scaling).
  void sphere(const vec4& center) {
    vec3 c = xyz(center);
    double r = center[3];
    if (tx_active()) {
      c = transform_point(c, tx_);
      r *= std::fabs(tx_scale_x());
    }
    b_.add(rayprobe::scene::sphere{c, r});
  }

  /// lib_output_cylcone with OUTPUT_CURVES: base and apex centres with their radii (w), moved by
  /// the current transform like sphere().
  void cylcone(const vec4& base_pt, const vec4& apex_pt) {
    vec3 base = xyz(base_pt), apex = xyz(apex_pt);
    double rb = base_pt[3], ra = apex_pt[3];
    if (tx_active()) {
      const double s = std::fabs(tx_scale_x());
      base = transform_point(base, tx_);
      rb *= s;
      apex = transform_point(apex, tx_);
      ra *= s;
    }
    b_.add(rayprobe::scene::cone{base, rb, apex, ra});
  }

  /// lib_output_polygon: drops each vertex closer than EPSILON2 to its successor (cyclically),
  /// outputs nothing if fewer than 3 remain, applies the current transform, and adds the polygon.
  /// Like the original, it works in place: `vert` holds the collapsed, transformed vertices
  /// afterwards. Returns the number of vertices output (0 if none).
  int polygon(int tot_vert, vec3* vert) {
    for (int i = 0; i < tot_vert;) {
      const vec3 d(vert[i][0] - vert[(i + 1) % tot_vert][0],
                   vert[i][1] - vert[(i + 1) % tot_vert][1],
                   vert[i][2] - vert[(i + 1) % tot_vert][2]);
      if (std::sqrt(dot3(d, d)) < epsilon2) {
        for (int j = i; j < tot_vert - 1; ++j) vert[j] = vert[j + 1];
        --tot_vert;
      } else {
        ++i;
      }
    }
    if (tot_vert < 3) return 0;
    if (tx_active())
      for (int i = 0; i < tot_vert; ++i) vert[i] = transform_point(vert[i], tx_);
    rayprobe::scene::polygon p;
    p.vertices.assign(vert, vert + tot_vert);
    b_.add(std::move(p));
    return tot_vert;
  }

  // ---- libtx.c ----

  /// lib_tx_active: whether the current transform differs from the identity by more than EPSILON.
  bool tx_active() const {
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        if (std::fabs(tx_[i][j] - (i == j ? 1.0 : 0.0)) > epsilon) return true;
    return false;
  }
  /// lib_get_current_tx.
  const matrix& current_tx() const { return tx_; }
  /// lib_set_current_tx.
  void set_current_tx(const matrix& m) { tx_ = m; }
  /// lib_tx_push.
  void tx_push() { stack_.push_back(tx_); }
  /// lib_tx_pop (popping an empty stack does nothing, as in the library, which only complains).
  void tx_pop() {
    if (stack_.empty()) return;
    tx_ = stack_.back();
    stack_.pop_back();
  }
  /// lib_tx_rotate: the rotation applies before the current transform.
  void tx_rotate(axis a, double angle) { tx_ = multiply(rotate_matrix(a, angle), tx_); }
  /// lib_tx_scale.
  void tx_scale(const vec3& v) { tx_ = multiply(scale_matrix(v), tx_); }
  /// lib_tx_translate.
  void tx_translate(const vec3& v) { tx_ = multiply(translate_matrix(v), tx_); }

  /// The underlying builder, for whatever the routines above do not cover.
  builder& target() { return b_; }

 private:
  /// The x scale factor lib_tx_unwind finds for the current transform: the length of its first
  /// row after dividing by the homogeneous [3][3]. (For a singular transform the library leaves it
  /// undefined; we return the same length.)
  double tx_scale_x() const {
    const double h = tx_[3][3];
    vec3 row0(tx_[0][0], tx_[0][1], tx_[0][2]);
    if (h != 0.0) {
      row0[0] /= h;
      row0[1] /= h;
      row0[2] /= h;
    }
    return std::sqrt(dot3(row0, row0));
  }

  scene& s_;
  builder b_;
  matrix tx_ = identity_matrix();
  std::vector<matrix> stack_;
};

}  // namespace rayprobe::scene::spd::detail::lib

RAYPROBE_SPD_STRICT_FP_END
