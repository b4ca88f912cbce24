// rayprobe_povray_style: the POV-Ray-style tracer on an SPD scene, instrumented with the POV-Ray
// adapter. Measured by `rayprobe measure`, one process per run:
//
//   rayprobe measure --estimator per-call -- rayprobe_povray_style --scene balls:2 --res 128
//
// Run alone, it makes a counted run of its own and prints its S and D figures (the counts).
//
//   rayprobe_povray_style --scene NAME[:SIZE] [--res N] [--bm 0|1] [--light-shift D] [--image
//   out.ppm]
//                         [--format text|markdown|csv|json|latex]
#include <iostream>
#include <string>

#include "common/spd_options.hpp"
#include "povray_style.hpp"
#include "rayprobe/method/report.hpp"
#include "rayprobe/povray/povray.hpp"
#include "rayprobe/probe/hash.hpp"
#include "rayprobe/scene/spd/spd.hpp"

namespace {

std::uint64_t image_hash(const rayprobe::tp::image& img) {
  return rayprobe::hash::fnv1a64(img.rgb.data(), img.rgb.size() * sizeof(img.rgb[0]));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app(
      "The POV-Ray-style tracer on an SPD scene, instrumented with the POV-Ray adapter. Measured\n"
      "by `rayprobe measure`, one process per run:\n"
      "  rayprobe measure --estimator per-call -- rayprobe_povray_style --scene balls:2 --res 128\n"
      "Run alone, it makes a counted run of its own and prints its S and D figures (the counts).\n",
      "rayprobe_povray_style");
  std::string scene_arg, image;
  rayprobe::output_format fmt = rayprobe::output_format::text;
  double light_shift = 0;
  int bounding = static_cast<int>(povray_style::Options{}.method);
  povray_style::Options opt;
  app.add_option("--scene", scene_arg, "the SPD scene, name[:size]")
      ->required()
      ->check(rayprobe::options::sized_scene_name());
  rayprobe::options::add_resolution(app, opt.width, "pixels across and down the image", 1, 8192,
                                    "--res");
  app.add_option("--bm", bounding, "POV-Ray's bounding method: 0 none, 1 bounding boxes")
      ->check(CLI::IsMember({0, 1}))
      ->capture_default_str();
  app.add_option("--light-shift", light_shift,
                 "move the first light by (D, D/2, 0): other shadow rays, the same objects")
      ->type_name("D");
  app.add_option("--image", image, "also write the image as a PPM file")->type_name("FILE.ppm");
  rayprobe::options::add_format(app, fmt, "how the counted run's row is printed");
  rayprobe::options::parse(app, argc, argv);
  opt.height = opt.width;
  opt.method = static_cast<povray_style::Bounding>(bounding);
  try {
    const rayprobe::scene::spd::sized_name named =
        rayprobe::scene::spd::parse_sized_name(scene_arg);
    scene_arg = named.text();  // "name:size", the size given or the paper's
    auto sc = rayprobe::scene::spd::generate(named);
    // A scene option: the first light moved by (D, D/2, 0) (other shadow rays, the same objects).
    if (light_shift != 0 && !sc.lights.empty())
      sc.lights[0].position += rayprobe::scene::vec3(light_shift, light_shift / 2, 0.0);
    auto& session = rayprobe::povray::session::instance();
    session.configure(
        scene_arg, "povray_style " + std::to_string(opt.width) + "x" + std::to_string(opt.height),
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
      if (o.counted.issued(k) != run.invariants.issued(k) ||
          o.counted.hits(k) != run.invariants.hits(k))
        throw rayprobe::divergence_error("povray_style", std::string("the hooks counted other ") +
                                                             rayprobe::name(k) +
                                                             " queries than the probe");
    rayprobe::result_table t;
    t.title = scene_arg + " (counted run)";
    t.settings = {{"testing procedure",
                   "povray_style " + std::to_string(opt.width) + "x" + std::to_string(opt.height)}};
    t.rows.push_back(rayprobe::compute(o));
    rayprobe::render(std::cout, t, fmt);
    if (!image.empty()) rayprobe::tp::write_ppm(img, image);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "rayprobe_povray_style: " << e.what() << "\n";
    return 1;
  }
}
