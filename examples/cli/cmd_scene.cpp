// `rayprobe scene`: writes an SPD scene as NFF or POV-Ray SDL, or describes a scene file.

#include <sys/resource.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <rayprobe/probe/error.hpp>
#include <rayprobe/scene/nff.hpp>
#include <rayprobe/scene/pov.hpp>
#include <rayprobe/scene/scene.hpp>
#include <rayprobe/scene/spd/spd.hpp>

#include "args.hpp"
#include "atomic_output.hpp"
#include "commands.hpp"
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

int write_spd_scene(const arg_parser& args, const std::string& name, bool size_given, int size,
                    const std::string& output, std::string format, bool timed) {
  if (output.empty())
    throw command_line_error("missing -o FILE (the output file; '-' for standard output)",
                             args.usage());
  if (format.empty())
    format = ends_with(output, ".pov") || ends_with(output, ".inc") ? "pov" : "nff";
  if (format != "nff" && format != "pov")
    throw command_line_error("unknown format '" + format + "'; expected nff or pov", args.usage());
  const scene::spd::entry* entry = nullptr;
  for (const auto& e : scene::spd::catalogue())
    if (name == e.name) entry = &e;
  if (!entry)
    throw command_line_error("unknown scene '" + name + "'; valid scenes: " + scene_names(),
                             args.usage());
  const int factor = size_given ? size : entry->paper_size;
  const auto t0 = std::chrono::steady_clock::now();
  const scene::scene s = scene::spd::generate(name, factor);
  if (timed)
    report_time("generated " + name + ":" + std::to_string(factor) + ", " +
                    std::to_string(s.objects.size()) + " objects,",
                seconds_since(t0));
  const auto t1 = std::chrono::steady_clock::now();
  atomic_output out(output);
  if (format == "pov") {
    scene::write_pov(s, out.stream());
  } else {
    scene::write_nff(s, out.stream());
  }
  out.commit();
  if (timed) report_time("wrote " + format + " to " + output, seconds_since(t1));
  return 0;
}

}  // namespace

int run_scene(const std::vector<std::string>& argv) {
  std::string name, output, format, info;
  int size = 0;
  bool timed = false;
  arg_parser args(
      "rayprobe scene NAME [--size S] -o FILE [--format nff|pov] [--time]\n"
      "rayprobe scene --info FILE [--time]",
      "Writes the SPD scene NAME at size factor S (default: the size of the 1987 paper) as NFF,\n"
      "or as POV-Ray 3.7 SDL with --format pov (the default for a .pov or .inc output file).\n"
      "The file appears only when complete. With --info, describes an NFF or glTF file: object\n"
      "counts by kind, bounding box, lights, view and number of materials. --time prints how long\n"
      "generating, writing or loading took, and the peak memory, on standard error.\n"
      "\nscenes: " +
          scene_names());
  args.positional("NAME", "SPD scene: " + scene_names(), &name)
      .option("size", 's', "S", "size factor (a whole number >= 1)", &size)
      .option("output", 'o', "FILE", "output file, '-' for standard output", &output)
      .option("format", 'f', "FMT", "nff or pov (default: from the output file's extension)",
              &format)
      .option("info", 'i', "FILE", "describe an NFF or glTF scene file instead", &info)
      .flag("time", 't', "print generation, write or load time and peak memory (stderr)", &timed);
  if (!args.parse(argv)) {
    std::cout << args.help();
    return 0;
  }
  if (args.seen("info")) {
    if (args.seen("NAME") || args.seen("output") || args.seen("size") || args.seen("format"))
      throw command_line_error("--info takes only the file to describe", args.usage());
    const std::string kind = scene_file_format(info);
    const auto t0 = std::chrono::steady_clock::now();
    const scene::scene s = load_scene_file(info);
    if (timed)
      report_time("loaded " + info + ", " + std::to_string(s.objects.size()) + " objects,",
                  seconds_since(t0));
    describe_scene(s, kind, std::cout);
    return 0;
  }
  if (!args.seen("NAME"))
    throw command_line_error("missing scene NAME (one of " + scene_names() + ")", args.usage());
  return write_spd_scene(args, name, args.seen("size"), size, output, format, timed);
}

}  // namespace rayprobe::cli
