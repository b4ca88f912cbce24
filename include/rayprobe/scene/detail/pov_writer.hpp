#pragma once
/// \file scene/detail/pov_writer.hpp
/// POV-Ray 3.7 scene language output of a scene: the mapping is described in scene/pov.hpp.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <glm/geometric.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "../../probe/error.hpp"
#include "../scene.hpp"
#include "nff_print.hpp"

namespace rayprobe::scene::detail {

/// POV-Ray's horizontal `angle` and the right/up length ratio that reproduce an NFF view, whose
/// angle spans the centres of the outermost pixels in both directions (see write_pov).
struct pov_camera_mapping {
  double angle_deg = 0;  ///< POV `angle`: horizontal field of view between the image edges
  double right_len = 1;  ///< |right| with |up| = 1
};

/// Computes pov_camera_mapping for a view; usage_error when the angle is not in (0, 180).
inline pov_camera_mapping pov_map_camera(const view& v) {
  if (!(v.angle > 0 && v.angle < 180) || v.width < 1 || v.height < 1)
    RAYPROBE_THROW(usage_error("rayprobe.pov", "cannot map a view with angle " +
                                                   std::to_string(v.angle) + " and resolution " +
                                                   std::to_string(v.width) + "x" +
                                                   std::to_string(v.height)));
  constexpr double pi = 3.14159265358979323846;
  const double t = std::tan(v.angle * pi / 360.0);
  // The outermost pixel centres lie (n-1)/n of the half-extent from the image centre.
  const double kx = v.width > 1 ? double(v.width) / double(v.width - 1) : 1.0;
  const double ky = v.height > 1 ? double(v.height) / double(v.height - 1) : 1.0;
  pov_camera_mapping m;
  m.angle_deg = 2.0 * std::atan(t * kx) * 180.0 / pi;
  m.right_len = kx / ky;
  return m;
}

/// Writes POV-Ray text with exact numbers.
class pov_writer {
 public:
  pov_writer(const scene& s, std::ostream& out) : s_(s), p_(out, "rayprobe.pov") {}

  void run() {
    header();
    camera();
    lights();
    materials();
    for (std::size_t i = 0; i < s_.objects.size(); ++i) object_at(i);
    p_.flush();
  }

 private:
  void check(const vec3& v, const char* what, std::size_t i) {
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) fail_finite(what, i);
  }
  void check(double x, const char* what, std::size_t i) {
    if (!std::isfinite(x)) fail_finite(what, i);
  }
  [[noreturn]] static void fail_finite(const char* what, std::size_t i) {
    RAYPROBE_THROW(usage_error("rayprobe.pov", std::string("cannot write a non-finite ") + what +
                                                   " (item " + std::to_string(i) + ")"));
  }

  nff_printer& num(double x) { return p_.shortest(x); }
  nff_printer& vec(const vec3& v) {
    p_.ch('<');
    num(v.x).text(", ");
    num(v.y).text(", ");
    return num(v.z).ch('>');
  }

  void header() {
    p_.text("// POV-Ray 3.7 scene written by rayprobe");
    if (!s_.name.empty()) {
      std::string name = s_.name;
      for (char& c : name)
        if (c == '\n' || c == '\r') c = ' ';  // keep the name inside its // comment
      p_.text(" from ").text(name.c_str());
    }
    p_.text(
        "\n"
        "// Mapping: NFF angle spans the outermost pixel centres, horizontally and vertically;\n"
        "// POV angle spans the image edges horizontally, so angle = 2 atan(tan(a/2) W/(W-1)) and\n"
        "// |right| : |up| = (W/(W-1)) : (H/(H-1)), for rendering at the NFF resolution.\n"
        "// right is negative: NFF is right-handed. No ambient term; Kd = diffuse, Ks = phong and\n"
        "// reflection, Shine = phong_size, T = transmit with interior ior. Lights without colour\n"
        "// get 1/sqrt(number of lights), as the SPD programs give renderers other than NFF.\n"
        "#version 3.7;\n"
        "global_settings { max_trace_level 5 assumed_gamma 1 }\n");
    check(s_.background, "background colour", 0);
    p_.text("background { color rgb ");
    vec(s_.background).text(" }\n");
  }

  void camera() {
    const view& v = s_.camera;
    check(v.from, "view 'from'", 0);
    check(v.at, "view 'at'", 0);
    check(v.up, "view 'up'", 0);
    const pov_camera_mapping m = pov_map_camera(v);
    p_.text("// NFF view: angle ").g(v.angle).text(", resolution ").d(v.width).ch(' ').d(v.height);
    p_.text(", hither ").g(v.hither).text(" (no POV equivalent); render with +W").d(v.width);
    p_.text(" +H").d(v.height).ch('\n');
    p_.text("camera {\n  perspective\n  location ");
    vec(v.from).text("\n  right -x*");
    num(m.right_len).text("\n  up y\n  sky ");
    vec(v.up).text("\n  angle ");
    num(m.angle_deg).text("\n  look_at ");
    vec(v.at).text("\n}\n");
  }

  void lights() {
    const double grey = s_.lights.empty() ? 1.0 : 1.0 / std::sqrt(double(s_.lights.size()));
    for (std::size_t i = 0; i < s_.lights.size(); ++i) {
      const light& l = s_.lights[i];
      check(l.position, "light position", i);
      const vec3 c = l.has_color ? l.color : vec3(grey);
      check(c, "light colour", i);
      p_.text("light_source { ");
      vec(l.position).text(" color rgb ");
      vec(c).text(" }\n");
    }
  }

  void materials() {
    for (std::size_t i = 0; i < s_.materials.size(); ++i) {
      const material& m = s_.materials[i];
      check(m.color, "material colour", i);
      for (double x : {m.kd, m.ks, m.shine, m.t, m.ior}) check(x, "material parameter", i);
      p_.text("#declare RP_M").d(static_cast<long long>(i)).text(" = material {\n  texture {\n");
      p_.text("    pigment { color rgbt <");
      num(m.color.x).text(", ");
      num(m.color.y).text(", ");
      num(m.color.z).text(", ");
      num(std::max(0.0, m.t)).text("> }\n");
      p_.text("    finish { ambient 0 diffuse ");
      num(m.kd);
      if (m.ks > 0) {
        p_.text(" phong ");
        num(m.ks);
        if (m.shine > 0) {
          p_.text(" phong_size ");
          num(m.shine);
        }
        p_.text(" reflection ");
        num(m.ks);
      }
      p_.text(" }\n  }\n");
      if (m.t > 0 && m.ior > 0) {
        p_.text("  interior { ior ");
        num(m.ior).text(" }\n");
      }
      p_.text("}\n");
    }
  }

  void tail(std::size_t material) {
    p_.text(" material { RP_M").d(static_cast<long long>(material)).text(" } }\n");
  }

  void triangle(const vec3& a, const vec3& b, const vec3& c, std::size_t material) {
    p_.text("triangle { ");
    vec(a).text(", ");
    vec(b).text(", ");
    vec(c);
    tail(material);
  }

  void smooth(const vec3* v, const vec3* n, std::size_t material) {
    const vec3 zero(0.0);
    if (n[0] == zero || n[1] == zero || n[2] == zero) {  // POV cannot interpolate a zero normal
      triangle(v[0], v[1], v[2], material);
      return;
    }
    p_.text("smooth_triangle { ");
    for (int k = 0; k < 3; ++k) {
      vec(v[k]).text(", ");
      vec(n[k]);
      if (k < 2) p_.text(", ");
    }
    tail(material);
  }

  // Whether POV-Ray 3.7 keeps a polygon with these points. Its Compute_Polygon takes the plane
  // through the first point spanned by the first offset u with |u|^2 > 1e-10 and the next offset
  // v with |v|^2 and |u x v|^2 > 1e-10, and silently drops the polygon (no warning) when no such
  // pair exists or a point lies farther than 1e-10 (absolute) from that plane.
  static bool pov_keeps_polygon(const std::vector<vec3>& p) {
    constexpr double eps = 1e-10;
    const std::size_t n = p.size();
    const vec3 o = p[0];
    std::size_t i = 1;
    vec3 u(0.0);
    for (; i < n; ++i) {
      u = p[i] - o;
      if (glm::dot(u, u) > eps) break;
    }
    if (i >= n) return false;
    vec3 w(0.0);
    for (++i; i < n; ++i) {
      const vec3 v = p[i] - o;
      w = glm::cross(u, v);
      if (glm::dot(v, v) > eps && glm::dot(w, w) > eps) break;
    }
    if (i >= n) return false;
    w = glm::normalize(w);
    for (const vec3& q : p)
      if (std::abs(glm::dot(q - o, w)) > eps) return false;
    return true;
  }

  // The points moved onto their best-fit plane (Newell normal through the centroid) when none is
  // farther from it than NFF's printing noise (6 significant digits of the largest coordinate or
  // of the size); false when the polygon is not planar in that sense or has no normal.
  static bool flatten(const std::vector<vec3>& p, std::vector<vec3>& out) {
    vec3 n(0.0), c(0.0);
    double scale = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const vec3& a = p[i];
      const vec3& b = p[(i + 1) % p.size()];
      n += vec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
      c += a;
      scale = std::max({scale, std::abs(a.x), std::abs(a.y), std::abs(a.z), glm::length(b - a)});
    }
    const double len = glm::length(n);
    if (!(len > 0)) return false;
    n /= len;
    c /= double(p.size());
    out.clear();
    for (const vec3& a : p) {
      const double d = glm::dot(a - c, n);
      if (std::abs(d) > 1e-5 * scale) return false;
      out.push_back(a - d * n);
    }
    return true;
  }

  void polygon_at(const std::vector<vec3>& verts, std::size_t material) {
    const std::vector<vec3>* pts = &verts;
    if (!pov_keeps_polygon(verts)) {
      pts = nullptr;
      if (flatten(verts, flat_) && pov_keeps_polygon(flat_)) pts = &flat_;
    }
    if (pts == nullptr) {  // not planar enough for POV's polygon: a fan from the first vertex
      for (std::size_t k = 1; k + 1 < verts.size(); ++k)
        triangle(verts[0], verts[k], verts[k + 1], material);
      return;
    }
    p_.text("polygon { ").d(static_cast<long long>(pts->size() + 1));
    for (const vec3& v : *pts) {
      p_.text(", ");
      vec(v);
    }
    p_.text(", ");
    vec((*pts)[0]);  // POV closes a sub-polygon by repeating its first point
    tail(material);
  }

  void object_at(std::size_t i) {
    const object& o = s_.objects[i];
    if (o.material >= s_.materials.size())
      RAYPROBE_THROW(usage_error("rayprobe.pov", "object " + std::to_string(i) +
                                                     " names material " +
                                                     std::to_string(o.material) + " of " +
                                                     std::to_string(s_.materials.size())));
    const std::size_t m = o.material;
    switch (o.kind()) {
      case shape_kind::sphere: {
        const auto& s = std::get<sphere>(o.geometry);
        check(s.center, "sphere centre", i);
        check(s.radius, "sphere radius", i);
        p_.text("sphere { ");
        vec(s.center).text(", ");
        num(std::abs(s.radius));  // NFF's negative radius (inside visible) is a side, not a size
        tail(m);
        break;
      }
      case shape_kind::cone: {
        const auto& c = std::get<cone>(o.geometry);
        check(c.base, "cone base", i);
        check(c.apex, "cone apex", i);
        check(c.base_radius, "cone radius", i);
        check(c.apex_radius, "cone radius", i);
        if (c.base == c.apex) {
          p_.text("// object ").d(static_cast<long long>(i)).text(": degenerate cone skipped\n");
          break;
        }
        p_.text("cone { ");
        vec(c.base).text(", ");
        num(std::abs(c.base_radius)).text(", ");
        vec(c.apex).text(", ");
        num(std::abs(c.apex_radius)).text(" open");
        tail(m);
        break;
      }
      case shape_kind::polygon: {
        const auto& g = std::get<polygon>(o.geometry);
        for (const vec3& v : g.vertices) check(v, "polygon vertex", i);
        const std::size_t n = g.vertices.size();
        if (n < 3) {
          p_.text("// object ")
              .d(static_cast<long long>(i))
              .text(": polygon of < 3 vertices skipped\n");
        } else if (n == 3) {
          triangle(g.vertices[0], g.vertices[1], g.vertices[2], m);
        } else {
          polygon_at(g.vertices, m);
        }
        break;
      }
      case shape_kind::patch: {
        const auto& g = std::get<patch>(o.geometry);
        const std::size_t n = g.vertices.size();
        if (n < 3 || g.normals.size() != n) {
          p_.text("// object ").d(static_cast<long long>(i)).text(": malformed patch skipped\n");
          break;
        }
        for (std::size_t k = 0; k < n; ++k) {
          check(g.vertices[k], "patch vertex", i);
          check(g.normals[k], "patch normal", i);
        }
        for (std::size_t k = 1; k + 1 < n; ++k) {  // a fan from the first vertex
          const vec3 v[3] = {g.vertices[0], g.vertices[k], g.vertices[k + 1]};
          const vec3 nn[3] = {g.normals[0], g.normals[k], g.normals[k + 1]};
          smooth(v, nn, m);
        }
        break;
      }
    }
  }

  const scene& s_;
  nff_printer p_;
  std::vector<vec3> flat_;  // scratch for flatten()
};

}  // namespace rayprobe::scene::detail
