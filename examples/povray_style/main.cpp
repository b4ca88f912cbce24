// rayprobe_povray_style: the POV-Ray-style tracer on an SPD scene, instrumented with the POV-Ray
// adapter. Measured by `rayprobe measure`, one process per run:
//
//   rayprobe measure --estimator per-call -- rayprobe_povray_style --scene balls:2 --res 128
//
// Run alone, it makes a counted run of its own and prints its S and D figures (the counts).
//
//   rayprobe_povray_style --scene NAME:SIZE [--res N] [--bm 0|1] [--light-shift D] [--image out.ppm]
//                         [--format text|markdown|csv|json|latex]
#include <cstdlib>
#include <iostream>
#include <string>

#include "povray_style.hpp"
#include "rayprobe/probe/hash.hpp"
#include "rayprobe/povray/povray.hpp"
#include "rayprobe/method/report.hpp"
#include "rayprobe/scene/spd/spd.hpp"

namespace {

int usage(const std::string& why) {
  std::cerr << "rayprobe_povray_style: " << why << "\n"
            << "usage: rayprobe_povray_style --scene NAME:SIZE [--res N] [--bm 0|1] [--light-shift D]\n"
               "         [--image FILE.ppm] [--format text|markdown|csv|json|latex]\n";
  return 2;
}

std::uint64_t image_hash(const rayprobe::tp::image& img) {
  return rayprobe::hash::fnv1a64(img.rgb.data(), img.rgb.size() * sizeof(img.rgb[0]));
}

}  // namespace

int main(int argc, char** argv) {
  std::string scene_arg, image, format = "text";
  double light_shift = 0;
  povray_style::Options opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) return {};
      return argv[++i];
    };
    if (a == "--scene") scene_arg = value();
    else if (a == "--res") opt.width = opt.height = std::atoi(value().c_str());
    else if (a == "--bm") opt.method = static_cast<povray_style::Bounding>(std::atoi(value().c_str()));
    else if (a == "--light-shift") light_shift = std::atof(value().c_str());
    else if (a == "--image") image = value();
    else if (a == "--format") format = value();
    else return usage("unknown argument '" + a + "'");
  }
  const auto colon = scene_arg.find(':');
  if (colon == std::string::npos) return usage("--scene NAME:SIZE is required");
  if (opt.width < 1 || opt.width > 8192) return usage("--res must be in [1, 8192]");
  if (opt.method != povray_style::Bounding::none && opt.method != povray_style::Bounding::bbox)
    return usage("--bm must be 0 or 1");
  try {
    const rayprobe::output_format fmt = rayprobe::parse_output_format(format);
    auto sc = rayprobe::scene::spd::generate(scene_arg.substr(0, colon), std::atoi(scene_arg.substr(colon + 1).c_str()));
    // A scene option: the first light moved by (D, D/2, 0) (other shadow rays, the same objects).
    if (light_shift != 0 && !sc.lights.empty())
      sc.lights[0].position += rayprobe::scene::vec3(light_shift, light_shift / 2, 0.0);
    auto& session = rayprobe::povray::session::instance();
    session.configure(scene_arg, "povray_style " + std::to_string(opt.width) + "x" + std::to_string(opt.height),
                      "povray_style");
    if (session.run().active()) {  // a run of `rayprobe measure`: the build opens the phase
      povray_style::Scene scene(sc, opt);
      povray_style::Tracer tracer(scene);
      const auto img = tracer.render();
      session.render_done();
      if (!image.empty()) rayprobe::tp::write_ppm(img, image);
      return session.finish(image_hash(img)) ? 0 : 1;
    }
    // Alone: a counted run in this process, its S and D figures.
    povray_style::Scene scene(sc, opt);
    povray_style::Tracer tracer(scene);
    auto& probe = session.probe();
    const rayprobe::counts_since window;
    probe.begin_count(session.info());
    const auto img = tracer.render();
    const rayprobe::probe_run run = probe.end();
    rayprobe::observations o;
    o.scene = scene_arg;
    o.rsa = session.rsa();
    o.objects = session.objects();
    o.counted = window.elapsed();
    o.census = session.census_of();
    for (auto k : rayprobe::all_query_kinds)
      if (o.counted.issued(k) != run.invariants.issued(k) || o.counted.hits(k) != run.invariants.hits(k))
        throw rayprobe::divergence_error("povray_style", std::string("the hooks counted other ") + rayprobe::name(k) +
                                                             " queries than the probe");
    rayprobe::result_table t;
    t.title = scene_arg + " (counted run)";
    t.settings = {{"testing procedure", "povray_style " + std::to_string(opt.width) + "x" + std::to_string(opt.height)}};
    t.rows.push_back(rayprobe::compute(o));
    rayprobe::render(std::cout, t, fmt);
    if (!image.empty()) rayprobe::tp::write_ppm(img, image);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "rayprobe_povray_style: " << e.what() << "\n";
    return 1;
  }
}
