#pragma once
/// \file scene/pov.hpp
/// POV-Ray 3.7 scene language output, to look at a scene (an SPD scene, a read NFF file) with
/// POV-Ray.
///
/// Mapping: spheres as `sphere`; cones and cylinders as open `cone`; triangles as `triangle`,
/// other polygons as `polygon` (closed vertex list) when POV-Ray keeps them — it silently drops a
/// polygon with a point off its plane by more than 1e-10, so one off by no more than NFF's 6-digit
/// printing noise is first moved onto its best-fit plane — else as a triangle fan; patches as
/// `smooth_triangle` (a fan for more than 3 vertices; `triangle` where a normal is zero); NFF's
/// negative radii (inside visible) become their absolute value. The camera keeps NFF's rays: NFF's
/// angle spans the centres of the outermost pixels both ways, POV's `angle` the image edges
/// horizontally, so POV angle = 2 atan(tan(a/2) W/(W-1)) and |right| : |up| = (W/(W-1)) : (H/(H-1))
/// (1 for a square image), `right` negative because NFF is right-handed, `sky` = NFF up; render
/// with +W and +H of the NFF resolution. Each `f` becomes a `material`: pigment colour with
/// transmit T, finish `ambient 0 diffuse Kd phong Ks phong_size Shine reflection Ks`, and
/// `interior { ior }` when T > 0. A light without colour gets 1/sqrt(number of lights), the scale
/// the SPD programs give renderers other than NFF. Numbers are printed exactly (shortest form
/// that reads back as the same double).

#include <fstream>
#include <ostream>
#include <string>

#include "../probe/error.hpp"
#include "detail/pov_writer.hpp"
#include "scene.hpp"

namespace rayprobe::scene {

/// Writes s in the POV-Ray 3.7 scene language; usage_error for non-finite values.
inline void write_pov(const scene& s, std::ostream& out) { detail::pov_writer(s, out).run(); }

/// Writes s as a POV-Ray 3.7 scene file; io_error("rayprobe.pov", ...) if it cannot be written.
inline void write_pov_file(const scene& s, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) RAYPROBE_THROW(io_error("rayprobe.pov", "cannot create file", location{path, 0, 0}));
  detail::pov_writer(s, out).run();
  out.close();
  if (!out) RAYPROBE_THROW(io_error("rayprobe.pov", "writing failed", location{path, 0, 0}));
}

}  // namespace rayprobe::scene
