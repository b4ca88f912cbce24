// A toy renderer instrumented with rayprobe's core layer only: its own acceleration structure
// (a root over clusters of spheres), hooks in its traversal, a probe at its query site (the
// objects' own indices as ids), a census, and rayprobe::measure, which runs the protocol —
// counted run, replays of the ideal RSA, timed runs — and gives the row of the minimum test output.
//
//   instrument_example [--size N] [--image out.ppm] [--format text|markdown|csv|json|latex]

#include <rayprobe/method/measure.hpp>
#include <rayprobe/rayprobe.hpp>

#include "common/options.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace toy {

struct vec {
  double x, y, z;
};
inline vec operator+(vec a, vec b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline vec operator-(vec a, vec b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline vec operator*(vec a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline double dot(vec a, vec b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline vec normalize(vec a) { return a * (1.0 / std::sqrt(dot(a, a))); }

struct ray {
  vec o, d;
  double tmax;
};
struct sphere {
  vec c;
  double r;
};

/// The renderer's ray-object test: nearest t in (1e-9, tmax), or -1.
inline double hit(const sphere& s, const ray& r) {
  const vec oc = r.o - s.c;
  const double b = dot(oc, r.d), c = dot(oc, oc) - s.r * s.r, disc = b * b - c;
  if (disc < 0) return -1;
  const double q = std::sqrt(disc);
  for (double t : {-b - q, -b + q})
    if (t > 1e-9 && t < r.tmax) return t;
  return -1;
}

/// The renderer's acceleration structure: a root (generic node) over clusters (elementary nodes),
/// each with a bounding sphere and its spheres.
struct clusters {
  struct cluster {
    sphere bound;
    std::vector<int> ids;
  };
  std::vector<cluster> cells;

  void build(const std::vector<sphere>& s, int per_side) {
    cells.assign(static_cast<std::size_t>(per_side * per_side), {});
    for (int i = 0; i < static_cast<int>(s.size()); ++i) {
      const int cx = std::clamp(static_cast<int>((s[i].c.x + 1) / 2 * per_side), 0, per_side - 1);
      const int cz = std::clamp(static_cast<int>((s[i].c.z + 1) / 2 * per_side), 0, per_side - 1);
      cells[static_cast<std::size_t>(cz * per_side + cx)].ids.push_back(i);
    }
    for (auto& c : cells) {
      vec mid{0, 0, 0};
      for (int id : c.ids) mid = mid + s[id].c;
      if (!c.ids.empty()) mid = mid * (1.0 / static_cast<double>(c.ids.size()));
      double r = 0;
      for (int id : c.ids) r = std::max(r, std::sqrt(dot(s[id].c - mid, s[id].c - mid)) + s[id].r);
      c.bound = {mid, r};
    }
  }

  /// Closest hit: the object id or -1; `t` receives its distance. Instrumented with the hooks.
  int closest(const std::vector<sphere>& s, ray r, double& t) const {
    RAYPROBE_STEP_GENERIC();  // the root
    int best = -1;
    for (const auto& c : cells) {
      if (c.ids.empty() || hit(c.bound, r) < 0) {
        if (c.ids.empty()) {
          RAYPROBE_STEP_LEAF(0);  // an empty cell entered (its test is free)
        }
        continue;
      }
      RAYPROBE_STEP_LEAF(c.ids.size());
      for (int id : c.ids) {
        const double h = hit(s[id], r);
        RAYPROBE_TEST(h > 0);
        if (h > 0) {
          r.tmax = h;
          best = id;
        }
      }
    }
    t = r.tmax;
    return best;
  }

  rayprobe::census census() const {
    rayprobe::census c;
    c.add_generic();
    for (const auto& cell : cells) c.add_elementary(cell.ids.size());
    return c;
  }
};

/// The testing procedure: primary rays through a size × size image and a shadow ray per hit.
/// `answer(kind, ray, t)` is the RSA (the real one, or the replay of the ideal RSA).
template <class Answer>
std::vector<unsigned char> render(int size, const std::vector<sphere>& s, Answer&& answer) {
  std::vector<unsigned char> img(static_cast<std::size_t>(3 * size * size));
  const vec eye{0, 1.2, -3}, light{2, 4, -2};
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const vec d = normalize(vec{(x + 0.5) / size * 2 - 1, 1 - (y + 0.5) / size * 2 - 0.4, 1.6});
      double t;
      const int id = answer(rayprobe::query_kind::primary, ray{eye, d, 1e30}, t);
      double shade = 0.1;
      if (id >= 0) {
        const vec p = eye + d * t, n = normalize(p - s[static_cast<std::size_t>(id)].c);
        const vec l = light - p;
        const double dist = std::sqrt(dot(l, l));
        const double lambert = dot(n, l * (1 / dist));
        double ts;
        if (lambert > 0 &&
            answer(rayprobe::query_kind::shadow, ray{p + n * 1e-7, l * (1 / dist), dist}, ts) < 0)
          shade += 0.9 * lambert;
      }
      const auto v = static_cast<unsigned char>(std::min(255.0, shade * 255));
      const std::size_t k = static_cast<std::size_t>(3 * (y * size + x));
      img[k] = v;
      img[k + 1] = static_cast<unsigned char>(id >= 0 ? v : 40);
      img[k + 2] = static_cast<unsigned char>(id >= 0 ? v / 2 : 80);
    }
  return img;
}

}  // namespace toy

int main(int argc, char** argv) {
  CLI::App app(
      "A toy renderer (a carpet of spheres, clusters of spheres as its acceleration\n"
      "structure) instrumented with rayprobe's core layer; rayprobe::measure runs the\n"
      "protocol and prints the row of the minimum test output.\n",
      "instrument_example");
  int size = 512;
  std::string image;
  rayprobe::output_format format = rayprobe::output_format::text;
  rayprobe::options::add_resolution(app, size, "pixels across the image", 1, 8192, "--size");
  app.add_option("--image", image, "also write the image as a PPM file");
  rayprobe::options::add_format(app, format);
  rayprobe::options::parse(app, argc, argv);
  try {
    // The scene: a 24 × 24 carpet of spheres.
    std::vector<toy::sphere> spheres;
    for (int i = 0; i < 24; ++i)
      for (int j = 0; j < 24; ++j)
        spheres.push_back(
            {{-1 + (i + 0.5) / 12, 0.03 * ((i * 7 + j * 3) % 5), -1 + (j + 0.5) / 12}, 0.04});

    // The probe at the query site: the hit's object is the sphere's index; one test of one sphere.
    struct hit {
      int id = -1;
      double t = 0;
    };
    auto probe = rayprobe::make_probe<toy::ray, hit>(
        [](const hit& h) { return h.id; },
        [&spheres](int id, const toy::ray& r, hit& h) {
          h.t = toy::hit(spheres[static_cast<std::size_t>(id)], r);
          h.id = h.t > 0 ? id : -1;
          return h.t > 0;
        },
        [](const toy::ray& r) {
          return rayprobe::fingerprint_of(r.o.x, r.o.y, r.o.z, r.d.x, r.d.y, r.d.z, r.tmax);
        });
    toy::clusters rsa;
    std::vector<unsigned char> img;
    auto answer = [&](rayprobe::query_kind kind, const toy::ray& r, double& t) {
      hit h;
      const bool found = probe.shoot(kind, r, h, [&](const toy::ray& q, hit& out) {
        out.id = rsa.closest(spheres, q, out.t);
        return out.id >= 0;
      });
      t = h.t;
      return found ? h.id : -1;
    };
    rayprobe::renderer renderer;
    renderer.scene = "carpet:" + std::to_string(size);
    renderer.rsa = "clusters:8x8";
    renderer.objects = spheres.size();
    renderer.build = [&] { rsa.build(spheres, 8); };
    renderer.render = [&] {
      img = toy::render(size, spheres, answer);
      std::uint64_t h =
          1469598103934665603ull;  // FNV-1a of the image: every run must make the same
      for (unsigned char c : img) h = (h ^ c) * 1099511628211ull;
      return h;
    };
    renderer.census = [&] { return rsa.census(); };
    rayprobe::measure_settings settings;
    settings.repeats = 5;
    settings.max_cv = 0.10;
    const rayprobe::minimum_test_output row = rayprobe::measure(probe, renderer, settings);
    rayprobe::render(
        std::cout,
        rayprobe::measured_table({row}, settings,
                                 "primary rays at pixel centres + one shadow ray per lit hit",
                                 "Minimum test output: toy renderer, clusters RSA"),
        format);
    if (!image.empty()) {
      std::ofstream f(image, std::ios::binary);
      f << "P6\n" << size << " " << size << "\n255\n";
      f.write(reinterpret_cast<const char*>(img.data()), static_cast<std::streamsize>(img.size()));
      if (!f) throw rayprobe::io_error("rayprobe.example", "cannot write " + image);
      std::cerr << "wrote " << image << "\n";
    }
  } catch (const rayprobe::error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
