// `rayprobe scene`: writes an SPD scene as NFF or POV-Ray SDL, or describes a scene file.

#include <sys/resource.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <rayprobe/probe/error.hpp>
#include <rayprobe/scene/nff.hpp>
#include <rayprobe/scene/pov.hpp>
#include <rayprobe/scene/scene.hpp>
#include <rayprobe/scene/spd/spd.hpp>

#include "atomic_output.hpp"
#include "commands.hpp"
#include "options.hpp"
#include "scene_files.hpp"

namespace rayprobe::cli {

namespace {

/// "balls, gears, …" from the SPD registry.
std::string scene_names() {
  std::string s;
  for (const auto& e : scene::spd::catalogue()) s += (s.empty() ? "" : ", ") + std::string(e.name);
  return s;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The process's peak resident memory in MiB (getrusage; Linux reports KiB).
double peak_memory_mib() {
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) != 0) return 0;
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

/// "<what> in 0.412 s" and the process's peak memory, for --time (on standard error, so the
/// scene written to standard output stays clean).
void report_time(const std::string& what, double secs) {
  char line[64];
  std::snprintf(line, sizeof line, " in %.3f s (peak memory %.1f MiB)", secs, peak_memory_mib());
  std::cerr << what << line << "\n";
}

bool ends_with(const std::string& s, const std::string& tail) {
  if (s.size() < tail.size()) return false;
  std::string end = s.substr(s.size() - tail.size());
  std::transform(end.begin(), end.end(), end.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return end == tail;
}

/// The options of `rayprobe scene`.
struct scene_options {
  std::string name, output, format, info;
  int size = 0;
  bool timed = false;
  CLI::Option *name_opt = nullptr, *size_opt = nullptr, *output_opt = nullptr,
              *format_opt = nullptr, *info_opt = nullptr;
};

int write_spd_scene(const scene_options& o) {
  if (o.output.empty())
    throw command_line_error("missing -o FILE (the output file; '-' for standard output)");
  const std::string format = !o.format.empty()                                            ? o.format
                             : ends_with(o.output, ".pov") || ends_with(o.output, ".inc") ? "pov"
                                                                                          : "nff";
  const scene::spd::entry* entry = scene::spd::find(o.name);
  if (!entry)
    throw command_line_error("unknown scene '" + o.name + "'; valid scenes: " + scene_names());
  const int factor = o.size_opt->count() ? o.size : entry->paper_size;
  const auto t0 = std::chrono::steady_clock::now();
  const scene::scene s = scene::spd::generate(o.name, factor);
  if (o.timed)
    report_time("generated " + o.name + ":" + std::to_string(factor) + ", " +
                    std::to_string(s.objects.size()) + " objects,",
                seconds_since(t0));
  const auto t1 = std::chrono::steady_clock::now();
  atomic_output out(o.output);
  if (format == "pov") {
    scene::write_pov(s, out.stream());
  } else {
    scene::write_nff(s, out.stream());
  }
  out.commit();
  if (o.timed) report_time("wrote " + format + " to " + o.output, seconds_since(t1));
  return 0;
}

int run_scene(const scene_options& o) {
  if (o.info_opt->count()) {
    if (o.name_opt->count() || o.output_opt->count() || o.size_opt->count() ||
        o.format_opt->count())
      throw command_line_error("--info takes only the file to describe");
    const std::string kind = scene_file_format(o.info);
    const auto t0 = std::chrono::steady_clock::now();
    const scene::scene s = load_scene_file(o.info);
    if (o.timed)
      report_time("loaded " + o.info + ", " + std::to_string(s.objects.size()) + " objects,",
                  seconds_since(t0));
    describe_scene(s, kind, std::cout);
    return 0;
  }
  if (!o.name_opt->count())
    throw command_line_error("missing scene NAME (one of " + scene_names() + ")");
  return write_spd_scene(o);
}

}  // namespace

command add_scene(CLI::App& program) {
  auto o = std::make_shared<scene_options>();
  CLI::App* c = add_command(
      program, "scene", "write an SPD scene as NFF or POV-Ray, or describe a scene file (--info)",
      "rayprobe scene NAME [--size S] -o FILE [--format nff|pov] [--time]\n"
      "rayprobe scene --info FILE [--time]",
      "Writes the SPD scene NAME at size factor S (default: the size of the 1987 paper) as NFF,\n"
      "or as POV-Ray 3.7 SDL with --format pov (the default for a .pov or .inc output file).\n"
      "The file appears only when complete. With --info, describes an NFF or glTF file: object\n"
      "counts by kind, bounding box, lights, view and number of materials. --time prints how long\n"
      "generating, writing or loading took, and the peak memory, on standard error.\n"
      "\nscenes: " +
          scene_names());
  o->name_opt = c->add_option("NAME", o->name, "SPD scene: " + scene_names());
  o->size_opt =
      c->add_option("-s,--size", o->size, "size factor (a whole number >= 1)")->type_name("S");
  o->output_opt = c->add_option("-o,--output", o->output, "output file, '-' for standard output")
                      ->type_name("FILE");
  o->format_opt = c->add_option("-f,--format", o->format,
                                "nff or pov (default: from the output file's extension)")
                      ->type_name("FMT")
                      ->check(CLI::IsMember({"nff", "pov"}));
  o->info_opt = c->add_option("-i,--info", o->info, "describe an NFF or glTF scene file instead")
                    ->type_name("FILE");
  c->add_flag("-t,--time", o->timed,
              "print generation, write or load time and peak memory (stderr)");
  return {c, [o] { return run_scene(*o); }};
}

}  // namespace rayprobe::cli
