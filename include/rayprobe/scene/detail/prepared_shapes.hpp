#pragma once
/// \file scene/detail/prepared_shapes.hpp
/// Compact per-kind records of prepared_scene and their ray tests.
///
/// Each test is a template on `Any`: true answers "is there a hit in [tmin, tmax]" and skips the
/// normals; false fills a hit record. None allocates, none is virtual, none returns NaN.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "../intersect_math.hpp"
#include "../ray.hpp"

namespace rayprobe::scene::detail {

using vec2 = glm::dvec2;

/// A sphere: centre and squared radius.
struct prepared_sphere {
  vec3 center;
  double radius2;
};

/// An open cone: base centre, unit axis toward the apex, height, base radius and radius slope k
/// (r(z) = r0 + k·z).
struct prepared_cone {
  vec3 base;
  double height;
  vec3 axis;
  double r0;
  double k;
};

/// A triangle: vertices in lexicographic order (x, then y, then z) and the unit normal of the
/// original vertex order (right-hand rule). The order makes every triangle evaluate a shared
/// edge with the same vertex first (see triangle_test).
struct prepared_triangle {
  vec3 a, b, c;
  vec3 normal;
};

/// A triangle patch: the triangle and the unit normals of its vertices a, b, c (in the sorted
/// order).
struct prepared_patch_triangle {
  prepared_triangle tri;
  vec3 na, nb, nc;
};

/// A polygon of any vertex count: unit normal, plane offset (n·x = offset), the two kept axes of
/// its projection, its 2D vertices points[first, first + count) and, for a patch, its vertex
/// normals normals[normal_first, normal_first + count).
///
/// A polygon of many vertices also has bands: its projection's y range cut into `bands` equal
/// bands from band_lo (band_scale bands per unit), band b listing the edges (edge e runs from
/// vertex e - 1, or count - 1 for e = 0, to vertex e) whose y extent reaches into it, in
/// band_edges[band_offsets[band_first + b], band_offsets[band_first + b + 1]). Only an edge
/// straddling the line through a point can change the crossings test's answer, and each such
/// edge is listed in the point's band, so the test need only walk that band. bands is 0 when
/// the polygon has none.
struct prepared_polygon {
  vec3 normal;
  double offset;
  std::uint32_t first;
  std::uint32_t count;
  std::uint32_t normal_first;
  std::uint8_t axis0;
  std::uint8_t axis1;
  std::uint32_t bands = 0;
  std::uint32_t band_first = 0;
  double band_lo = 0, band_scale = 0;
};

/// Polygons of at least this many vertices get bands, one per polygon_band_edges vertices.
inline constexpr std::uint32_t polygon_band_min = 16, polygon_band_edges = 4;

/// The band of a polygon holding y (the first or last for y outside the range); monotone in y.
RAYPROBE_ALWAYS_INLINE std::uint32_t polygon_band(const prepared_polygon& g, double y) {
  const double f = (y - g.band_lo) * g.band_scale;
  if (!(f >= 1)) return 0;
  if (!(f < static_cast<double>(g.bands))) return g.bands - 1;
  return static_cast<std::uint32_t>(f);
}

/// Polygon bands: offsets per band (bands + 1 per polygon) and the edges listed.
struct polygon_bands {
  std::vector<std::uint32_t> offsets;
  std::vector<std::uint32_t> edges;
};

/// Gives polygon g (its 2D vertices at v) bands, appended to b, when it has enough vertices.
inline void add_polygon_bands(prepared_polygon& g, const vec2* v, polygon_bands& b) {
  if (g.count < polygon_band_min) return;
  double lo = v[0].y, hi = v[0].y;
  for (std::uint32_t i = 1; i < g.count; ++i) {
    lo = std::min(lo, v[i].y);
    hi = std::max(hi, v[i].y);
  }
  if (!(hi > lo)) return;
  g.bands = g.count / polygon_band_edges;
  g.band_lo = lo;
  g.band_scale = g.bands / (hi - lo);
  if (!std::isfinite(g.band_scale)) {
    g.bands = 0;
    return;
  }
  g.band_first = static_cast<std::uint32_t>(b.offsets.size());
  std::vector<std::vector<std::uint32_t>> lists(g.bands);
  for (std::uint32_t e = 0; e < g.count; ++e) {
    const vec2& p = v[e == 0 ? g.count - 1 : e - 1];
    const vec2& q = v[e];
    const std::uint32_t a = polygon_band(g, std::min(p.y, q.y));
    const std::uint32_t z = polygon_band(g, std::max(p.y, q.y));
    for (std::uint32_t k = a; k <= z; ++k) lists[k].push_back(e);
  }
  for (const auto& l : lists) {
    b.offsets.push_back(static_cast<std::uint32_t>(b.edges.size()));
    b.edges.insert(b.edges.end(), l.begin(), l.end());
  }
  b.offsets.push_back(static_cast<std::uint32_t>(b.edges.size()));
}

/// Lexicographic order of points, x first.
inline bool lex_less(const vec3& p, const vec3& q) {
  if (p.x != q.x) return p.x < q.x;
  if (p.y != q.y) return p.y < q.y;
  return p.z < q.z;
}

/// Builds a triangle record; order[i] receives the original index of sorted vertex i.
inline prepared_triangle make_triangle(const vec3& a, const vec3& b, const vec3& c, int order[3]) {
  const vec3 v[3] = {a, b, c};
  order[0] = 0;
  order[1] = 1;
  order[2] = 2;
  if (lex_less(v[order[1]], v[order[0]])) std::swap(order[0], order[1]);
  if (lex_less(v[order[2]], v[order[1]])) std::swap(order[1], order[2]);
  if (lex_less(v[order[1]], v[order[0]])) std::swap(order[0], order[1]);
  prepared_triangle t;
  t.a = v[order[0]];
  t.b = v[order[1]];
  t.c = v[order[2]];
  t.normal = normalized_or(glm::cross(b - a, c - a), vec3(0, 0, 1));
  return t;
}

/// Largest magnitude of a direction's components.
RAYPROBE_ALWAYS_INLINE double max_component(const vec3& d) {
  const double x = std::abs(d.x), y = std::abs(d.y), z = std::abs(d.z);
  return x > y ? (x > z ? x : z) : (y > z ? y : z);
}

/// Whether the quadratic tests must rescale the direction: its squares would underflow or
/// overflow (components below 2^-500 or above 2^500).
RAYPROBE_ALWAYS_INLINE bool needs_rescale(double m) { return !(m >= 0x1p-500 && m <= 0x1p500); }

/// The ray with its direction scaled by a power of two (exactly) to a largest component in
/// [1, 2), its origin moved along it to the point nearest `centre`, and the interval unbounded;
/// a point at parameter u of the result is at t = (u + shift) * scale on r.
struct conditioned_ray {
  ray q;
  double shift, scale;
};
inline conditioned_ray condition(const ray& r, double m, const vec3& centre) {
  conditioned_ray c;
  const int e = std::ilogb(m);
  c.scale = std::ldexp(1.0, -e);
  c.q.dir = r.dir * c.scale;
  c.shift = glm::dot(centre - r.origin, c.q.dir) / glm::dot(c.q.dir, c.q.dir);
  c.q.origin = r.origin + c.shift * c.q.dir;
  c.q.tmin = -infinity;
  c.q.tmax = infinity;
  return c;
}

/// The first of a quadric's two roots on the conditioned ray that lies in r's interval, mapped
/// back to r's parameter: `test(q, hit)` finds the nearest root of q, the nearer first, then
/// beyond it.
template <bool Any, class Test>
bool first_root_in(const conditioned_ray& c, const ray& r, hit* out, Test&& test) {
  hit h;
  ray q = c.q;
  for (int i = 0; i < 2; ++i) {
    if (!test(q, &h)) return false;
    const double t = (h.t + c.shift) * c.scale;
    if (in_interval(t, r)) {
      if constexpr (!Any) {
        *out = h;
        out->t = t;
      }
      return true;
    }
    q.tmin = std::nextafter(h.t, infinity);
  }
  return false;
}

template <bool Any>
bool sphere_test_conditioned(const prepared_sphere& s, const ray& r, hit* out, double m);

/// Sphere test; the discriminant is taken from the ray's closest approach to the centre, which
/// keeps it accurate for small spheres far from the origin.
template <bool Any>
RAYPROBE_ALWAYS_INLINE bool sphere_test(const prepared_sphere& s, const ray& r, hit* out) {
  if (RAYPROBE_UNLIKELY(needs_rescale(max_component(r.dir))))
    return sphere_test_conditioned<Any>(s, r, out, max_component(r.dir));
  const vec3 oc = r.origin - s.center;
  const vec3& d = r.dir;
  const double a = glm::dot(d, d);
  if (!(a > 0)) return false;
  const double inv_a = 1.0 / a;
  const double b = glm::dot(oc, d);
  const vec3 l = oc - (b * inv_a) * d;
  const double disc = s.radius2 - glm::dot(l, l);  // (b² - a·c) / a
  if (!(disc >= 0)) return false;
  const double q = -(b + std::copysign(std::sqrt(a * disc), b));
  double t0 = 0, t1 = 0;
  if (q != 0) {
    t0 = (glm::dot(oc, oc) - s.radius2) / q;
    t1 = q * inv_a;
    if (t0 > t1) std::swap(t0, t1);
  }
  double t;
  if (in_interval(t0, r))
    t = t0;
  else if (in_interval(t1, r))
    t = t1;
  else
    return false;
  if constexpr (!Any) {
    out->t = t;
    out->geometric_normal = normalized_or(oc + t * d, vec3(0, 0, 1));
    out->shading_normal = out->geometric_normal;
  }
  return true;
}

/// sphere_test for a direction whose squares would underflow or overflow: on the conditioned ray,
/// each root mapped back to r's parameter.
template <bool Any>
bool sphere_test_conditioned(const prepared_sphere& s, const ray& r, hit* out, double m) {
  if (!(m > 0)) return false;
  return first_root_in<Any>(condition(r, m, s.center), r, out,
                            [&](const ray& q, hit* h) { return sphere_test<false>(s, q, h); });
}

template <bool Any>
bool cone_test_conditioned(const prepared_cone& c, const ray& r, hit* out, double m);

/// Open cone test in world space, from the components of origin and direction across the axis.
/// A ray from farther than 10^4 times the cone's size, or with a direction whose squares would
/// underflow or overflow, is conditioned first (cone_test_conditioned): from far away the
/// quadratic's discriminant cancels to noise and gives hits where there are none.
template <bool Any>
RAYPROBE_ALWAYS_INLINE bool cone_test(const prepared_cone& c, const ray& r, hit* out) {
  const double m = max_component(r.dir);
  const vec3 mid = c.base + (0.5 * c.height) * c.axis;
  const vec3 om = r.origin - mid;
  const double size = c.height + c.r0 + std::abs(c.k) * c.height;
  if (RAYPROBE_UNLIKELY(needs_rescale(m) || !(glm::dot(om, om) <= 1e8 * size * size)))
    return cone_test_conditioned<Any>(c, r, out, m);
  const vec3 oc = r.origin - c.base;
  const double oz = glm::dot(oc, c.axis);
  const double dz = glm::dot(r.dir, c.axis);
  const vec3 op = oc - oz * c.axis;
  const vec3 dp = r.dir - dz * c.axis;
  const double rz = c.r0 + c.k * oz;
  const double qa = glm::dot(dp, dp) - c.k * c.k * dz * dz;
  const double qb = glm::dot(op, dp) - c.k * rz * dz;
  const double qc = glm::dot(op, op) - rz * rz;
  double t[2];
  const int roots = solve_quadratic(qa, qb, qc, t[0], t[1]);
  for (int i = 0; i < roots; ++i) {
    if (!in_interval(t[i], r)) continue;
    const double z = oz + t[i] * dz;
    if (!(z >= 0 && z <= c.height)) continue;
    if constexpr (!Any) {
      // Gradient of |radial|² − r(z)²: radial − r(z)·k·axis, outward.
      const vec3 radial = op + t[i] * dp;
      const double radius = c.r0 + c.k * z;
      out->t = t[i];
      out->geometric_normal =
          normalized_or(radial - (radius * c.k) * c.axis, c.k < 0 ? c.axis : -c.axis);
      out->shading_normal = out->geometric_normal;
    }
    return true;
  }
  return false;
}

/// cone_test on the conditioned ray (direction rescaled, origin moved to the point nearest the
/// cone's centre), each root mapped back to r's parameter.
template <bool Any>
bool cone_test_conditioned(const prepared_cone& c, const ray& r, hit* out, double m) {
  if (!(m > 0)) return false;
  const conditioned_ray cr = condition(r, m, c.base + (0.5 * c.height) * c.axis);
  // The line passes farther from the centre than the cone reaches: no hit. Otherwise the
  // conditioned ray starts near the cone, so cone_test takes its plain path.
  const vec3 om = cr.q.origin - (c.base + (0.5 * c.height) * c.axis);
  const double size = c.height + c.r0 + std::abs(c.k) * c.height;
  if (!(glm::dot(om, om) <= size * size)) return false;
  return first_root_in<Any>(cr, r, out,
                            [&](const ray& q, hit* h) { return cone_test<false>(c, q, h); });
}

/// What the triangle tests of one ray share (the paper's per-ray set-up): z, the axis of the
/// direction's largest magnitude (the first of equal ones), and with x and y the next two axes
/// cyclically the shear sz = 1/d_z, sx = d_x·sz, sy = d_y·sz. z is -1 for a zero direction,
/// which no test hits.
struct triangle_ray {
  int z = -1;
  double sx = 0, sy = 0, sz = 0;
};

/// The set-up of a ray whose dominant direction axis is Z.
template <int Z>
RAYPROBE_ALWAYS_INLINE triangle_ray triangle_ray_axis(const ray& r) {
  constexpr int X = Z == 2 ? 0 : Z + 1;
  constexpr int Y = X == 2 ? 0 : X + 1;
  const double sz = 1.0 / r.dir[Z];
  return {Z, r.dir[X] * sz, r.dir[Y] * sz, sz};
}

/// The set-up of ray r's triangle tests. Each axis's branch makes its own (constant indices), so
/// a test made right after it (a query of one test) takes its axis's test without a switch.
RAYPROBE_ALWAYS_INLINE triangle_ray make_triangle_ray(const ray& r) {
  const double dx = std::abs(r.dir.x), dy = std::abs(r.dir.y), dz = std::abs(r.dir.z);
  if (dx >= dy && dx >= dz) return dx > 0 ? triangle_ray_axis<0>(r) : triangle_ray{};
  if (dy >= dz) return triangle_ray_axis<1>(r);
  return triangle_ray_axis<2>(r);
}

/// Watertight ray-triangle test (Woop, Benthin and Wald, JCGT 2013) in double precision, along
/// the ray's dominant direction axis Z, with the ray's shear sx, sy, sz (make_triangle_ray).
///
/// The vertices are moved into a frame where the ray is the Z axis (translate, then shear the
/// other two axes), and the three 2D edge functions are evaluated there. Because the vertices are
/// stored in lexicographic order, an edge shared by two triangles is evaluated by both with the
/// same operands in the same order, so its value is the same up to sign whatever the compiler
/// does with fused multiply-adds; a value 0 (the ray on the edge) counts as inside. A ray through
/// a shared edge or vertex therefore hits at least one of the triangles. Both windings are hit,
/// so the paper's axis swap for negative directions is not needed. On a hit, wa, wb, wc are the
/// barycentric weights of a, b, c.
template <int Z>
RAYPROBE_ALWAYS_INLINE bool triangle_test_axis(const prepared_triangle& tri, const ray& r,
                                               double sx, double sy, double sz, double& t,
                                               double& wa, double& wb, double& wc) {
  constexpr int X = Z == 2 ? 0 : Z + 1;
  constexpr int Y = X == 2 ? 0 : X + 1;
  const vec3 a = tri.a - r.origin, b = tri.b - r.origin, c = tri.c - r.origin;
  const double ax = a[X] - sx * a[Z], ay = a[Y] - sy * a[Z];
  const double bx = b[X] - sx * b[Z], by = b[Y] - sy * b[Z];
  const double cx = c[X] - sx * c[Z], cy = c[Y] - sy * c[Z];
  // Edge functions of b→c, c→a, a→b; each as f(p, q) = q.x·p.y − q.y·p.x with p before q in
  // the stored order (c→a as −f(a, c)).
  const double u = cx * by - cy * bx;
  const double v = -(cx * ay - cy * ax);
  const double w = bx * ay - by * ax;
  if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0)) return false;
  const double det = u + v + w;
  if (det == 0) return false;
  const double inv = 1.0 / det;
  t = (u * a[Z] + v * b[Z] + w * c[Z]) * sz * inv;
  if (!in_interval(t, r)) return false;
  wa = u * inv;
  wb = v * inv;
  wc = w * inv;
  return true;
}

/// The triangle test with the ray's set-up tr (make_triangle_ray(r); r's interval may have
/// changed since); false for a zero direction.
RAYPROBE_ALWAYS_INLINE bool triangle_test(const prepared_triangle& tri, const ray& r,
                                          const triangle_ray& tr, double& t, double& wa,
                                          double& wb, double& wc) {
  switch (tr.z) {
    case 0:
      return triangle_test_axis<0>(tri, r, tr.sx, tr.sy, tr.sz, t, wa, wb, wc);
    case 1:
      return triangle_test_axis<1>(tri, r, tr.sx, tr.sy, tr.sz, t, wa, wb, wc);
    case 2:
      return triangle_test_axis<2>(tri, r, tr.sx, tr.sy, tr.sz, t, wa, wb, wc);
    default:
      return false;
  }
}


/// Polygon test: plane, then the crossings test in the stored 2D projection, over the edges of
/// the hit point's band when the polygon has bands (b), over all of them otherwise; the same
/// answer either way. On a hit, px and py are the projected hit point.
RAYPROBE_ALWAYS_INLINE bool polygon_test(const prepared_polygon& g, const vec2* points,
                                         const polygon_bands& b, const ray& r, double& t,
                                         double& px, double& py) {
  const double den = glm::dot(g.normal, r.dir);
  if (den == 0) return false;
  t = (g.offset - glm::dot(g.normal, r.origin)) / den;
  if (!in_interval(t, r)) return false;
  px = r.origin[g.axis0] + t * r.dir[g.axis0];
  py = r.origin[g.axis1] + t * r.dir[g.axis1];
  const vec2* v = points + g.first;
  if (g.bands == 0)
    return crossings_inside(
        g.count, [v](std::size_t i) { return v[i].x; }, [v](std::size_t i) { return v[i].y; }, px,
        py);
  const std::uint32_t* o = b.offsets.data() + g.band_first + polygon_band(g, py);
  bool inside = false;
  for (std::uint32_t k = o[0]; k < o[1]; ++k) {
    const std::uint32_t e = b.edges[k];
    const vec2& p = v[e == 0 ? g.count - 1 : e - 1];
    const vec2& q = v[e];
    const double x0 = p.x - px, y0 = p.y - py, x1 = q.x - px, y1 = q.y - py;
    if ((y0 >= 0) != (y1 >= 0) && crosses_right(x0, y0, x1, y1)) inside = !inside;
  }
  return inside;
}

/// Shading normal of a polygon patch at the projected point (px, py), interpolated over the fan
/// from vertex 0 as in the reference (fan_shading_normal); the geometric normal as fallback.
inline vec3 fan_normal_2d(const prepared_polygon& g, const vec2* points, const vec3* normals,
                          double px, double py) {
  const vec2* v = points + g.first;
  const vec3* n = normals + g.normal_first;
  const vec2 q = vec2(px, py) - v[0];
  double best = -infinity;
  vec3 best_n = g.normal;
  for (std::uint32_t i = 1; i + 1 < g.count; ++i) {
    const vec2 e1 = v[i] - v[0], e2 = v[i + 1] - v[0];
    const double area = e1.x * e2.y - e1.y * e2.x;
    if (area == 0) continue;
    const double w1 = (q.x * e2.y - q.y * e2.x) / area;
    const double w2 = (e1.x * q.y - e1.y * q.x) / area;
    const double w0 = 1.0 - w1 - w2;
    const double lowest = std::min(w0, std::min(w1, w2));
    if (lowest > best) {
      best = lowest;
      best_n = w0 * n[0] + w1 * n[i] + w2 * n[i + 1];
      if (lowest >= 0) break;
    }
  }
  return normalized_or(best_n, g.normal);
}

}  // namespace rayprobe::scene::detail
