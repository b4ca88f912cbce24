#pragma once
/// \file scene/detail/nff_writer.hpp
/// NFF output in the exact text of the SPD library's NFF branches (lib_output_* in libpr1.c,
/// libpr2.c, libply.c): the same order (b, v, l, then f and objects), the same printf formats.

#include <cmath>
#include <cstddef>
#include <ostream>
#include <string>

#include "../../probe/error.hpp"
#include "../scene.hpp"
#include "nff_print.hpp"

namespace rayprobe::scene::detail {

/// Throws usage_error unless every component of v is finite (printf would print "nan"/"inf").
inline void nff_check_finite(const vec3& v, const char* what, std::size_t index) {
  if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
    RAYPROBE_THROW(usage_error("rayprobe.nff", std::string("cannot write a non-finite ") + what +
                                                   " (item " + std::to_string(index) + ")"));
}

/// Throws usage_error unless x is finite.
inline void nff_check_finite(double x, const char* what, std::size_t index) {
  if (!std::isfinite(x))
    RAYPROBE_THROW(usage_error("rayprobe.nff", std::string("cannot write a non-finite ") + what +
                                                   " (item " + std::to_string(index) + ")"));
}

/// `%g %g %g`.
inline void nff_put3(nff_printer& p, const vec3& v) { p.g(v.x).ch(' ').g(v.y).ch(' ').g(v.z); }

/// lib_output_color, NFF branch: `f %g %g %g %g %g %g %g %g` (Shine is the Phong power).
inline void nff_put_material(nff_printer& p, const material& m, std::size_t index) {
  nff_check_finite(m.color, "material colour", index);
  nff_check_finite(m.kd, "material Kd", index);
  nff_check_finite(m.ks, "material Ks", index);
  nff_check_finite(m.shine, "material Shine", index);
  nff_check_finite(m.t, "material T", index);
  nff_check_finite(m.ior, "material index of refraction", index);
  p.text("f ");
  nff_put3(p, m.color);
  p.ch(' ').g(m.kd).ch(' ').g(m.ks).ch(' ').g(m.shine).ch(' ').g(m.t).ch(' ').g(m.ior).ch('\n');
}

/// One object in the NFF branch of its SPD output routine.
inline void nff_put_object(nff_printer& p, const object& o, std::size_t index) {
  switch (o.kind()) {
    case shape_kind::sphere: {  // lib_output_sphere: `s %g %g %g %g`
      const auto& s = std::get<sphere>(o.geometry);
      nff_check_finite(s.center, "sphere centre", index);
      nff_check_finite(s.radius, "sphere radius", index);
      p.text("s ");
      nff_put3(p, s.center);
      p.ch(' ').g(s.radius).ch('\n');
      break;
    }
    case shape_kind::cone: {  // lib_output_cylcone, curves: `c ` `%g %g %g %g ` `%g %g %g %g\n`
      const auto& c = std::get<cone>(o.geometry);
      nff_check_finite(c.base, "cone base", index);
      nff_check_finite(c.apex, "cone apex", index);
      nff_check_finite(c.base_radius, "cone base radius", index);
      nff_check_finite(c.apex_radius, "cone apex radius", index);
      p.text("c ");
      nff_put3(p, c.base);
      p.ch(' ').g(c.base_radius).ch(' ');
      nff_put3(p, c.apex);
      p.ch(' ').g(c.apex_radius).ch('\n');
      break;
    }
    case shape_kind::polygon: {  // lib_output_polygon: `p %d` then `%g %g %g` per vertex
      const auto& g = std::get<polygon>(o.geometry);
      if (g.vertices.size() < 3)
        RAYPROBE_THROW(usage_error("rayprobe.nff",
                                   "cannot write a polygon with fewer than 3 "
                                   "vertices (object " +
                                       std::to_string(index) + ")"));
      p.text("p ").d(static_cast<long long>(g.vertices.size())).ch('\n');
      for (const vec3& v : g.vertices) {
        nff_check_finite(v, "polygon vertex", index);
        nff_put3(p, v);
        p.ch('\n');
      }
      break;
    }
    case shape_kind::patch: {  // split_polygon, NFF: `pp %d` then `%g %g %g %g %g %g` per vertex
      const auto& g = std::get<patch>(o.geometry);
      if (g.vertices.size() < 3 || g.normals.size() != g.vertices.size())
        RAYPROBE_THROW(usage_error("rayprobe.nff",
                                   "cannot write a patch with fewer than 3 vertices "
                                   "or not one normal per vertex (object " +
                                       std::to_string(index) + ")"));
      p.text("pp ").d(static_cast<long long>(g.vertices.size())).ch('\n');
      for (std::size_t i = 0; i < g.vertices.size(); ++i) {
        nff_check_finite(g.vertices[i], "patch vertex", index);
        nff_check_finite(g.normals[i], "patch normal", index);
        nff_put3(p, g.vertices[i]);
        p.ch(' ');
        nff_put3(p, g.normals[i]);
        p.ch('\n');
      }
      break;
    }
  }
}

/// Writes the whole scene; see write_nff.
inline void nff_write(const scene& s, std::ostream& out) {
  nff_printer p(out, "rayprobe.nff");
  // lib_output_background_color comes first in every SPD program, then lib_output_viewpoint.
  nff_check_finite(s.background, "background colour", 0);
  p.text("b ");
  nff_put3(p, s.background);
  p.ch('\n');

  const view& v = s.camera;
  nff_check_finite(v.from, "view 'from'", 0);
  nff_check_finite(v.at, "view 'at'", 0);
  nff_check_finite(v.up, "view 'up'", 0);
  nff_check_finite(v.angle, "view angle", 0);
  nff_check_finite(v.hither, "view hither", 0);
  p.text("v\nfrom ");
  nff_put3(p, v.from);
  p.text("\nat ");
  nff_put3(p, v.at);
  p.text("\nup ");
  nff_put3(p, v.up);
  p.text("\nangle ").g(v.angle).text("\nhither ").g(v.hither);
  p.text("\nresolution ").d(v.width).ch(' ').d(v.height).ch('\n');

  // lib_output_light prints the position only; a colour the scene carries follows NFF.TXT.
  for (std::size_t i = 0; i < s.lights.size(); ++i) {
    const light& l = s.lights[i];
    nff_check_finite(l.position, "light position", i);
    p.text("l ");
    nff_put3(p, l.position);
    if (l.has_color) {
      nff_check_finite(l.color, "light colour", i);
      p.ch(' ');
      nff_put3(p, l.color);
    }
    p.ch('\n');
  }

  // Materials are printed in list order as the objects reach them, unused ones included, so a
  // scene built in SPD order (or read from NFF) gets back its exact `f` sequence; an object whose
  // material was already passed gets its `f` line printed again.
  const std::size_t nm = s.materials.size();
  std::size_t next = 0;      // first material not yet printed
  std::size_t current = nm;  // material in effect (nm: none yet)
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const object& o = s.objects[i];
    const std::size_t m = o.material;
    if (m >= nm)
      RAYPROBE_THROW(usage_error("rayprobe.nff", "object " + std::to_string(i) +
                                                     " names material " + std::to_string(m) +
                                                     " of " + std::to_string(nm)));
    if (m != current) {
      if (m >= next) {
        for (; next <= m; ++next) nff_put_material(p, s.materials[next], next);
      } else {
        nff_put_material(p, s.materials[m], m);
      }
      current = m;
    }
    nff_put_object(p, o, i);
  }
  for (; next < nm; ++next) nff_put_material(p, s.materials[next], next);
  p.flush();
}

}  // namespace rayprobe::scene::detail
