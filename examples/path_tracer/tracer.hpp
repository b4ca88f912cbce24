// A small path tracer in the style of a hobby renderer: virtual "hittable" objects, a recursive
// BVH over them (random split axis, children of any kind), Lambertian, metal and glass materials,
// random sampling per pixel. It has no object ids of its own.
//
// It is instrumented for rayprobe: each line that ends in the marker "+rayprobe" was added for it,
// and each line that begins with the marker "//-rayprobe" is an original line that the next one
// replaces. Without them (docs/probe.md shows the difference) it is the renderer as it was; the
// build makes both, and a test checks that they render the same image.
#pragma once

#include <rayprobe/probe/probe.hpp>  // +rayprobe

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <vector>

namespace pt {

struct vec3 {
  double x = 0, y = 0, z = 0;
  vec3 operator-() const { return {-x, -y, -z}; }
  double operator[](int i) const { return i == 0 ? x : i == 1 ? y : z; }
  double length_squared() const { return x * x + y * y + z * z; }
  double length() const { return std::sqrt(length_squared()); }
};
inline vec3 operator+(vec3 a, vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline vec3 operator-(vec3 a, vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline vec3 operator*(vec3 a, vec3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
inline vec3 operator*(vec3 a, double t) { return {a.x * t, a.y * t, a.z * t}; }
inline vec3 operator*(double t, vec3 a) { return a * t; }
inline vec3 operator/(vec3 a, double t) { return a * (1 / t); }
inline double dot(vec3 a, vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline vec3 cross(vec3 a, vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline vec3 unit(vec3 v) { return v / v.length(); }
using color = vec3;

// The renderer's random numbers: one generator, seeded at the start of each render.
inline std::mt19937_64& rng() {
  static std::mt19937_64 g;
  return g;
}
inline double random_double() { return std::uniform_real_distribution<double>(0, 1)(rng()); }
inline double random_double(double lo, double hi) { return lo + (hi - lo) * random_double(); }
inline vec3 random_in_unit_sphere() {
  for (;;) {
    const vec3 p{random_double(-1, 1), random_double(-1, 1), random_double(-1, 1)};
    if (p.length_squared() < 1) return p;
  }
}
inline vec3 random_unit_vector() { return unit(random_in_unit_sphere()); }

struct ray {
  vec3 orig, dir;
  vec3 at(double t) const { return orig + t * dir; }
};

struct interval {
  double min, max;
  bool surrounds(double x) const { return min < x && x < max; }
};

class material;
class hittable;

struct hit_record {
  vec3 p, normal;
  const material* mat = nullptr;
  double t = 0;
  bool front_face = false;
  const hittable* object = nullptr;  // +rayprobe
  void set_face_normal(const ray& r, vec3 outward) {
    front_face = dot(r.dir, outward) < 0;
    normal = front_face ? outward : -outward;
  }
};

struct aabb {
  interval ax[3] = {{+1e300, -1e300}, {+1e300, -1e300}, {+1e300, -1e300}};
  static aabb around(const aabb& a, const aabb& b) {
    aabb c;
    for (int i = 0; i < 3; ++i) c.ax[i] = {std::min(a.ax[i].min, b.ax[i].min), std::max(a.ax[i].max, b.ax[i].max)};
    return c;
  }
  bool hit(const ray& r, interval t) const {
    for (int i = 0; i < 3; ++i) {
      const double inv = 1 / r.dir[i];
      double t0 = (ax[i].min - r.orig[i]) * inv, t1 = (ax[i].max - r.orig[i]) * inv;
      if (inv < 0) std::swap(t0, t1);
      t.min = std::max(t.min, t0);
      t.max = std::min(t.max, t1);
      if (t.max <= t.min) return false;
    }
    return true;
  }
};

class hittable {
 public:
  virtual ~hittable() = default;
  virtual bool hit(const ray& r, interval t, hit_record& rec) const = 0;
  virtual aabb bounds() const = 0;
};

class material {
 public:
  virtual ~material() = default;
  virtual bool scatter(const ray& in, const hit_record& rec, color& attenuation, ray& out) const = 0;
};

class lambertian : public material {
 public:
  explicit lambertian(color a) : albedo_(a) {}
  bool scatter(const ray&, const hit_record& rec, color& attenuation, ray& out) const override {
    vec3 d = rec.normal + random_unit_vector();
    if (d.length_squared() < 1e-16) d = rec.normal;
    out = {rec.p, d};
    attenuation = albedo_;
    return true;
  }

 private:
  color albedo_;
};

class metal : public material {
 public:
  metal(color a, double fuzz) : albedo_(a), fuzz_(fuzz < 1 ? fuzz : 1) {}
  bool scatter(const ray& in, const hit_record& rec, color& attenuation, ray& out) const override {
    const vec3 v = unit(in.dir);
    const vec3 reflected = v - 2 * dot(v, rec.normal) * rec.normal;
    out = {rec.p, reflected + fuzz_ * random_in_unit_sphere()};
    attenuation = albedo_;
    return dot(out.dir, rec.normal) > 0;
  }

 private:
  color albedo_;
  double fuzz_;
};

class dielectric : public material {
 public:
  explicit dielectric(double ior) : ior_(ior) {}
  bool scatter(const ray& in, const hit_record& rec, color& attenuation, ray& out) const override {
    attenuation = {1, 1, 1};
    const double eta = rec.front_face ? 1 / ior_ : ior_;
    const vec3 v = unit(in.dir);
    const double cos_t = std::min(dot(-v, rec.normal), 1.0), sin_t = std::sqrt(1 - cos_t * cos_t);
    double r0 = (1 - eta) / (1 + eta);
    r0 *= r0;
    const double schlick = r0 + (1 - r0) * std::pow(1 - cos_t, 5);
    if (eta * sin_t > 1 || schlick > random_double()) {
      out = {rec.p, v - 2 * dot(v, rec.normal) * rec.normal};
    } else {
      const vec3 perp = eta * (v + cos_t * rec.normal);
      const vec3 para = -std::sqrt(std::fabs(1 - perp.length_squared())) * rec.normal;
      out = {rec.p, perp + para};
    }
    return true;
  }

 private:
  double ior_;
};

class sphere : public hittable {
 public:
  sphere(vec3 c, double r, std::shared_ptr<material> m) : c_(c), r_(r), mat_(std::move(m)) {}
  bool hit(const ray& r, interval t, hit_record& rec) const override {
    const vec3 oc = c_ - r.orig;
    const double a = r.dir.length_squared(), h = dot(r.dir, oc), c = oc.length_squared() - r_ * r_;
    const double disc = h * h - a * c;
    if (disc < 0) return false;
    const double sq = std::sqrt(disc);
    double root = (h - sq) / a;
    if (!t.surrounds(root)) {
      root = (h + sq) / a;
      if (!t.surrounds(root)) return false;
    }
    rec.t = root;
    rec.p = r.at(root);
    rec.set_face_normal(r, (rec.p - c_) / r_);
    rec.mat = mat_.get();
    rec.object = this;  // +rayprobe
    return true;
  }
  aabb bounds() const override {
    aabb b;
    for (int i = 0; i < 3; ++i) b.ax[i] = {c_[i] - r_, c_[i] + r_};
    return b;
  }

 private:
  vec3 c_;
  double r_;
  std::shared_ptr<material> mat_;
};

// The BVH: each node holds two children of any kind — nodes, or objects at the bottom (one
// object is both children when a node spans one).
class bvh_node : public hittable {
 public:
  bvh_node(std::vector<std::shared_ptr<hittable>>& objects, std::size_t start, std::size_t end) {
    const int axis = static_cast<int>(random_double(0, 3)) % 3;
    auto less = [axis](const std::shared_ptr<hittable>& a, const std::shared_ptr<hittable>& b) {
      return a->bounds().ax[axis].min < b->bounds().ax[axis].min;
    };
    const std::size_t span = end - start;
    leaf = span <= 2;  // +rayprobe
    if (span == 1) {
      left = right = objects[start];
    } else if (span == 2) {
      left = objects[start];
      right = objects[start + 1];
    } else {
      std::sort(objects.begin() + static_cast<std::ptrdiff_t>(start), objects.begin() + static_cast<std::ptrdiff_t>(end), less);
      const std::size_t mid = start + span / 2;
      left = std::make_shared<bvh_node>(objects, start, mid);
      right = std::make_shared<bvh_node>(objects, mid, end);
    }
    box = aabb::around(left->bounds(), right->bounds());
  }
  bool hit(const ray& r, interval t, hit_record& rec) const override {
    RAYPROBE_STEP(leaf ? rayprobe::step_kind::elementary : rayprobe::step_kind::generic);  // +rayprobe
    if (!box.hit(r, t)) return false;
    const bool hit_left = left->hit(r, t, rec);
    const bool hit_right = right->hit(r, {t.min, hit_left ? rec.t : t.max}, rec);
    if (leaf) RAYPROBE_TEST(hit_left), RAYPROBE_TEST(hit_right);  // +rayprobe
    return hit_left || hit_right;
  }
  aabb bounds() const override { return box; }

  std::shared_ptr<hittable> left, right;
  aabb box;
  bool leaf = false;  ///< both children are objects  // +rayprobe
};

/// A scene of `n` × `n` small random spheres on a ground sphere, with three large ones.
inline std::vector<std::shared_ptr<hittable>> random_scene(int n) {
  std::vector<std::shared_ptr<hittable>> w;
  w.push_back(std::make_shared<sphere>(vec3{0, -1000, 0}, 1000, std::make_shared<lambertian>(color{0.5, 0.5, 0.5})));
  for (int a = -n / 2; a < n - n / 2; ++a)
    for (int b = -n / 2; b < n - n / 2; ++b) {
      const double choose = random_double();
      const vec3 c{a + 0.9 * random_double(), 0.2, b + 0.9 * random_double()};
      if ((c - vec3{4, 0.2, 0}).length() <= 0.9) continue;
      std::shared_ptr<material> m;
      if (choose < 0.8) m = std::make_shared<lambertian>(color{random_double() * random_double(), random_double() * random_double(), random_double() * random_double()});
      else if (choose < 0.95) m = std::make_shared<metal>(color{random_double(0.5, 1), random_double(0.5, 1), random_double(0.5, 1)}, random_double(0, 0.5));
      else m = std::make_shared<dielectric>(1.5);
      w.push_back(std::make_shared<sphere>(c, 0.2, m));
    }
  w.push_back(std::make_shared<sphere>(vec3{0, 1, 0}, 1.0, std::make_shared<dielectric>(1.5)));
  w.push_back(std::make_shared<sphere>(vec3{-4, 1, 0}, 1.0, std::make_shared<lambertian>(color{0.4, 0.2, 0.1})));
  w.push_back(std::make_shared<sphere>(vec3{4, 1, 0}, 1.0, std::make_shared<metal>(color{0.7, 0.6, 0.5}, 0.0)));
  return w;
}

struct query { ray r; interval t; };  // +rayprobe
inline auto probe = rayprobe::make_probe<query, hit_record>(  // +rayprobe
    [](const hit_record& h) { return h.object; },  // +rayprobe
    [](const hittable* o, const query& q, hit_record& h) { return o->hit(q.r, q.t, h); },  // +rayprobe
    [](const query& q) { return rayprobe::fingerprint_of(q.r.orig.x, q.r.orig.y, q.r.orig.z, q.r.dir.x, q.r.dir.y, q.r.dir.z); });  // +rayprobe

/// The camera: a pinhole looking from `from` at `at`, `width` × `height` pixels, `spp` random samples
/// per pixel, paths of at most `depth` bounces. Renders into 8-bit RGB.
inline constexpr double infinity = std::numeric_limits<double>::infinity();

struct camera {
  int width = 320, height = 180, spp = 8, depth = 10;
  vec3 from{13, 2, 3}, at{0, 0, 0};
  double vfov = 20;

  color trace(const ray& r, const hittable& world, int d) const {
    if (d <= 0) return {0, 0, 0};
    hit_record rec;
    const auto kind = d == depth ? rayprobe::query_kind::primary : rayprobe::query_kind::other;  // +rayprobe
    //-rayprobe if (world.hit(r, {0.001, infinity}, rec)) {
    if (probe.shoot(kind, {r, {0.001, infinity}}, rec, [&](const query& q, hit_record& h) { return world.hit(q.r, q.t, h); })) {  // +rayprobe
      color attenuation;
      ray out;
      if (rec.mat->scatter(r, rec, attenuation, out)) return attenuation * trace(out, world, d - 1);
      return {0, 0, 0};
    }
    const double a = 0.5 * (unit(r.dir).y + 1);
    return (1 - a) * color{1, 1, 1} + a * color{0.5, 0.7, 1.0};
  }

  std::vector<unsigned char> render(const hittable& world, std::uint64_t seed) const {
    rng().seed(seed);
    const double h = std::tan(vfov * 3.14159265358979323846 / 360);
    const vec3 w = unit(from - at), u = unit(cross({0, 1, 0}, w)), v = cross(w, u);
    const double vh = 2 * h * (from - at).length(), vw = vh * width / height;
    const vec3 du = u * (vw / width), dv = -v * (vh / height);
    const vec3 corner = from - (from - at) - u * (vw / 2) + v * (vh / 2);
    std::vector<unsigned char> img(static_cast<std::size_t>(3 * width * height));
    for (int j = 0; j < height; ++j)
      for (int i = 0; i < width; ++i) {
        color c;
        for (int s = 0; s < spp; ++s) {
          const vec3 p = corner + du * (i + random_double()) + dv * (j + random_double());
          c = c + trace({from, p - from}, world, depth);
        }
        for (int k = 0; k < 3; ++k) {
          const double g = std::sqrt(std::max(0.0, c[k] / spp));  // gamma 2
          img[static_cast<std::size_t>(3 * (j * width + i) + k)] = static_cast<unsigned char>(std::min(255.0, 256 * std::min(g, 0.999)));
        }
      }
    return img;
  }
};

}  // namespace pt
