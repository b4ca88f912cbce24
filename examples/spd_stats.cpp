// spd_stats: runs the SPD testing procedure on the scenes of the SPD Readme's statistics table
// at their paper sizes and prints our invariants beside the Readme's, with relative differences.
//
//   spd_stats [--rsa SPEC] [--threads N] [--images DIR] [--reference FILE] [--all] [scene ...]
//
// --all adds the SPD scenes the Readme has no figures for (jacks, lattice, sombrero), ours only.
// SPEC defaults to "bvh"; N to the hardware's thread count; FILE to the committed table
// tests/data/spd_readme_stats.txt. Exit status 1 when a column differs by more than 0.5%.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <rayprobe/rsa/registry.hpp>
#include <rayprobe/scene/prepared.hpp>
#include <rayprobe/scene/spd/spd.hpp>
#include <rayprobe/tp/spd_tracer.hpp>

#include "common/spd_options.hpp"

namespace {

struct reference_row {
  std::string scene;
  int size = 0;
  double eye_hits = 0, reflect = 0, refract = 0, shadow = 0;
  bool has_reference = true;
};

std::vector<reference_row> read_reference(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw rayprobe::io_error("spd_stats", "cannot open the reference table", {path});
  std::vector<reference_row> rows;
  std::string line;
  std::uint64_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    reference_row r;
    if (!(ls >> r.scene >> r.size >> r.eye_hits >> r.reflect >> r.refract >> r.shadow))
      throw rayprobe::parse_error("spd_stats", "expected: scene size eye reflect refract shadow",
                                  {path, n, 1});
    rows.push_back(r);
  }
  return rows;
}

std::string default_reference() {
  std::string here = __FILE__;
  const std::size_t slash = here.find_last_of('/');
  here = slash == std::string::npos ? "." : here.substr(0, slash);
  return here + "/../tests/data/spd_readme_stats.txt";
}

// "+0.012%" or "n/a" when both are zero.
std::string rel(double ours, double ref, double& worst, bool has_reference) {
  if (!has_reference) return "-";
  if (ref == 0 && ours == 0) return "0";
  if (ref == 0) {
    worst = INFINITY;
    return "(ref 0)";
  }
  const double d = (ours - ref) / ref;
  worst = std::fmax(worst, std::fabs(d));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.3f%%", 100 * d);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app(
      "Runs the SPD testing procedure on the scenes of the SPD Readme's statistics table at their\n"
      "paper sizes and prints our invariants beside the Readme's, with relative differences.\n",
      "spd_stats");
  std::string spec = "bvh", reference = default_reference(), images;
  unsigned threads = 0;
  std::vector<std::string> only;
  bool all = false;
  rayprobe::options::add_rsa(app, spec, "the RSA the procedure runs on");
  rayprobe::options::add_threads(app, threads, "worker threads (default: the hardware's count)");
  app.add_option("--images", images, "write each scene's image into this directory");
  app.add_option("--reference", reference, "the Readme's statistics table")
      ->check(CLI::ExistingFile)
      ->default_str("tests/data/spd_readme_stats.txt");
  app.add_flag(
      "--all", all,
      "add the SPD scenes the Readme has no figures for (jacks, lattice, sombrero), ours only");
  std::vector<std::string> scene_names;
  for (const rayprobe::scene::spd::entry& e : rayprobe::scene::spd::catalogue())
    scene_names.push_back(e.name);
  app.add_option("scene", only, "only these scenes (default: every scene of the table)")
      ->check(CLI::IsMember(scene_names));
  app.footer("Exit status 1 when a column differs by more than 0.5%.");
  rayprobe::options::parse(app, argc, argv);
  try {
    std::vector<reference_row> rows = read_reference(reference);
    if (all)
      for (const rayprobe::scene::spd::entry& e : rayprobe::scene::spd::catalogue()) {
        bool listed = false;
        for (const reference_row& r : rows) listed = listed || r.scene == e.name;
        if (listed) continue;
        reference_row r;
        r.scene = e.name;
        r.size = e.paper_size;
        r.has_reference = false;
        rows.push_back(r);
      }
    double worst_all = 0;
    std::printf("%-10s %-8s %10s %10s %9s  %10s %10s %9s  %10s %10s %9s  %10s %10s %9s  %7s %7s\n",
                "scene", "tp", "eye hits", "Readme", "diff", "reflect", "Readme", "diff",
                "refr+tir", "Readme", "diff", "shadow", "Readme", "diff", "TB s", "TR s");
    for (const reference_row& r : rows) {
      if (!only.empty() && std::find(only.begin(), only.end(), r.scene) == only.end()) continue;
      const rayprobe::scene::scene s = rayprobe::scene::spd::generate(r.scene, r.size);
      auto prepared = std::make_shared<const rayprobe::scene::prepared_scene>(s);
      const rayprobe::rsa::built_rsa rsa = rayprobe::rsa::build(spec, prepared);
      rayprobe::tp::spd_settings st;
      st.threads = threads;
      st.make_image = !images.empty();
      st.progress = rayprobe::tp::terminal_progress(s.name);
      const rayprobe::tp::spd_result res = rayprobe::tp::trace_spd(s, *rsa.timed, st);
      const rayprobe::tp::ray_counts& c = res.counts;
      using rayprobe::query_kind;
      const double eye = double(c.hits_of(query_kind::primary));
      const double refl = double(c.issued_of(query_kind::reflected));
      const double refr = double(c.issued_of(query_kind::refracted) + c.tir);
      const double shadow = double(c.issued_of(query_kind::shadow));
      double worst = 0;
      const bool h = r.has_reference;
      const std::string d1 = rel(eye, r.eye_hits, worst, h), d2 = rel(refl, r.reflect, worst, h),
                        d3 = rel(refr, r.refract, worst, h), d4 = rel(shadow, r.shadow, worst, h);
      auto ref = [h](double v) { return h ? std::to_string(static_cast<long long>(v)) : "-"; };
      std::printf(
          "%-10s %-8s %10.0f %10s %9s  %10.0f %10s %9s  %10.0f %10s %9s  %10.0f %10s %9s  %7.3f "
          "%7.2f\n",
          (r.scene + ":" + std::to_string(r.size)).c_str(), "spd", eye, ref(r.eye_hits).c_str(),
          d1.c_str(), refl, ref(r.reflect).c_str(), d2.c_str(), refr, ref(r.refract).c_str(),
          d3.c_str(), shadow, ref(r.shadow).c_str(), d4.c_str(), rsa.build_seconds, res.seconds);
      std::printf("%-10s   counts: %s (refracted %llu + tir %llu)\n", "", c.str().c_str(),
                  static_cast<unsigned long long>(c.issued_of(query_kind::refracted)),
                  static_cast<unsigned long long>(c.tir));
      std::fflush(stdout);
      worst_all = std::fmax(worst_all, worst);
      if (!images.empty()) {
        const std::string path = images + "/" + r.scene + rayprobe::tp::preferred_image_extension();
        rayprobe::tp::write_image(res.picture, path);
      }
    }
    std::printf("largest relative difference: %.3f%% (target 0.5%%); RSA %s, %s\n", 100 * worst_all,
                spec.c_str(),
                rayprobe::tp::spd_settings_string(rayprobe::tp::spd_settings{}, 512).c_str());
    return worst_all <= 0.005 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "spd_stats: %s\n", e.what());
    return 2;
  }
}
