// The hobby path tracer (tracer.hpp) measured by rayprobe: its scene, its BVH's census, and one
// call of rayprobe::measure that runs the whole protocol and prints the minimum test output.
// Built twice: as is, and from the tracer without its "+rayprobe" lines (PATH_TRACER_PLAIN),
// which only renders; both print the image's hash with --hash, and a test compares them.
//
//   path_tracer [--width W] [--height H] [--spp S] [--depth D] [--grid N] [--repeats K]
//               [--format text|markdown|csv|json|latex] [--image out.ppm] [--hash]

#include "tracer.hpp"

#include <CLI/CLI.hpp>

#ifndef PATH_TRACER_PLAIN
#include <rayprobe/method/measure.hpp>
#endif

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace {

struct options {
  int width = 160, height = 90, spp = 8, depth = 10, grid = 22, repeats = 5;
  std::string format = "text", image;
  bool hash = false;
};

// Reads the command line into `o`: the exit status for --help (0) or a mistake (2), or -1 to go on.
int parse(int argc, char** argv, options& o) {
  CLI::App app("The hobby path tracer, measured by rayprobe (built without the instrumentation it\n"
               "only renders).\n",
               "path_tracer");
  app.add_option("--width", o.width, "image width in pixels")->check(CLI::Range(1, 8192))->capture_default_str();
  app.add_option("--height", o.height, "image height in pixels")->check(CLI::Range(1, 8192))->capture_default_str();
  app.add_option("--spp", o.spp, "random samples per pixel")->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_option("--depth", o.depth, "bounces per path, at most")->check(CLI::Range(1, 1000))->capture_default_str();
  app.add_option("--grid", o.grid, "the scene's grid of random spheres, N x N")->check(CLI::Range(0, 1000))->capture_default_str();
  app.add_option("--repeats", o.repeats, "timed runs of the measurement")->check(CLI::Range(1, 1000))->capture_default_str();
  app.add_option("--format", o.format, "how the minimum test output is printed")
      ->check(CLI::IsMember({"text", "markdown", "csv", "json", "latex", "txt", "md", "tex"}))
      ->capture_default_str();
  app.add_option("--image", o.image, "also write the image as a PPM file")->type_name("out.ppm");
  app.add_flag("--hash", o.hash, "only render (the probe off) and print the image's hash");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // the help, or the mistake naming its option
  }
  return -1;
}

std::uint64_t fnv1a(const std::vector<unsigned char>& b) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : b) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

bool write_ppm(const std::string& path, const std::vector<unsigned char>& img, int w, int h) {
  std::ofstream f(path, std::ios::binary);
  f << "P6\n" << w << " " << h << "\n255\n";
  f.write(reinterpret_cast<const char*>(img.data()), static_cast<std::streamsize>(img.size()));
  return static_cast<bool>(f);
}

#ifndef PATH_TRACER_PLAIN
// The census walk: a node whose children are objects is an elementary node (one reference when
// both children are the same object), every other node a generic one.
void walk(const pt::hittable& h, rayprobe::census& c) {
  const auto* n = dynamic_cast<const pt::bvh_node*>(&h);
  if (!n) return;
  if (n->leaf) {
    c.add_elementary(n->left == n->right ? 1 : 2);
    return;
  }
  c.add_generic();
  walk(*n->left, c);
  walk(*n->right, c);
}
#endif

}  // namespace

int main(int argc, char** argv) {
  options o;
  if (const int status = parse(argc, argv, o); status >= 0) return status;
  pt::rng().seed(42);
  const std::vector<std::shared_ptr<pt::hittable>> objects = pt::random_scene(o.grid);
  std::shared_ptr<pt::bvh_node> world;
  auto build = [&] {
    pt::rng().seed(7);  // the BVH's random split axes
    std::vector<std::shared_ptr<pt::hittable>> list = objects;
    world = std::make_shared<pt::bvh_node>(list, 0, list.size());
  };
  pt::camera cam;
  cam.width = o.width;
  cam.height = o.height;
  cam.spp = o.spp;
  cam.depth = o.depth;
  std::vector<unsigned char> image;
  auto render = [&] {
    image = cam.render(*world, 1);
    return fnv1a(image);
  };
  auto write_image = [&] {
    if (o.image.empty()) return true;
    if (!write_ppm(o.image, image, o.width, o.height)) {
      std::fprintf(stderr, "path_tracer: cannot write %s\n", o.image.c_str());
      return false;
    }
    std::fprintf(stderr, "wrote %s\n", o.image.c_str());
    return true;
  };
#ifdef PATH_TRACER_PLAIN
  build();
  const std::uint64_t h = render();
  if (o.hash) std::printf("%016llx\n", static_cast<unsigned long long>(h));
  return write_image() ? 0 : 1;
#else
  try {
    const rayprobe::output_format format = rayprobe::parse_output_format(o.format);
    if (o.hash) {  // a render with the probe off: the image the renderer makes when not measured
      build();
      std::printf("%016llx\n", static_cast<unsigned long long>(render()));
      return write_image() ? 0 : 1;
    }
    // ---- the measurement: what a renderer's main adds ----
    rayprobe::renderer r;
    r.scene = "random spheres:" + std::to_string(o.grid);
    r.rsa = "bvh_node";
    r.objects = objects.size();
    r.build = build;
    r.render = render;
    r.census = [&] {
      rayprobe::census c;
      walk(*world, c);
      return c;
    };
    rayprobe::measure_settings s;
    s.repeats = o.repeats;
    s.progress = [](const char* phase, int i, int n) { std::fprintf(stderr, "\r%-8s %d/%d ", phase, i + 1, n); };
    const rayprobe::minimum_test_output row = rayprobe::measure(pt::probe, r, s);
    std::fprintf(stderr, "\r%20s\r", "");
    const std::string tp = std::to_string(o.width) + " x " + std::to_string(o.height) + " pixels, " +
                           std::to_string(o.spp) + " random samples per pixel, paths of up to " +
                           std::to_string(o.depth) + " bounces";
    rayprobe::render(std::cout, rayprobe::measured_table({row}, s, tp, "Minimum test output: a hobby path tracer"), format);
    // ---- end ----
    return write_image() ? 0 : 1;
  } catch (const rayprobe::error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
#endif
}
