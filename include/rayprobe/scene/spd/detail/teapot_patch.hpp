#pragma once
/// \file scene/spd/detail/teapot_patch.hpp
/// The two SPD library pieces only the teapot needs beyond common.hpp: DOT4 and
/// lib_output_polypatch for a triangle.

#include <string>
#include <vector>

#include "../../../probe/error.hpp"
#include "common.hpp"

RAYPROBE_SPD_STRICT_FP_BEGIN

namespace rayprobe::scene::spd::detail {

/// DOT4.
inline double dot4(const lib::vec4& a, const lib::vec4& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}

/// lib_output_polypatch for three vertices: the library's polygon splitter hands a triangle
/// through unchanged (no degenerate-vertex check, unlike lib_output_polygon). Transforms are not
/// ported here (no generator using it sets one): usage_error if one is active.
inline void polypatch_triangle(lib::output& out, const vec3 (&vert)[3], const vec3 (&norm)[3]) {
  if (out.tx_active())
    RAYPROBE_THROW(usage_error("rayprobe.spd", "polypatch_triangle under a transform"));
  patch p;
  p.vertices.assign(vert, vert + 3);
  p.normals.assign(norm, norm + 3);
  out.target().add(std::move(p));
}

}  // namespace rayprobe::scene::spd::detail

RAYPROBE_SPD_STRICT_FP_END
