#pragma once
// What the Google Benchmark programs share: their command line (Google Benchmark's flags, then
// the program's own options through CLI11, common/spd_options.hpp), and a console reporter that
// keeps each benchmark's counters for the summary table a program prints after the run.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "common/spd_options.hpp"

namespace rayprobe::bench {

namespace detail {
inline const CLI::App*& help_app() {
  static const CLI::App* app = nullptr;
  return app;
}
// What --help prints: the program's options, then Google Benchmark's flags.
inline void print_help() {
  if (const CLI::App* app = help_app()) std::fputs(app->help().c_str(), stdout);
  std::fputs("Google Benchmark's flags (read first):\n", stdout);
  benchmark::PrintDefaultHelp();
}
}  // namespace detail

/// Small size factors of the ten SPD scenes (the paper's are 4 4 4 12 6 7 2 12 6 11), so that a
/// run over all of them takes about a minute: rayprobe_gbench's and rayprobe_gbench_costs'
/// default scenes.
inline const std::vector<std::string>& small_scenes() {
  static const std::vector<std::string> names = {"balls:2", "gears:2", "jacks:2",    "lattice:4",
                                                 "mount:4", "rings:3", "sombrero:1", "teapot:6",
                                                 "tetra:4", "tree:6"};
  return names;
}

/// Reads the command line of a Google Benchmark program: benchmark::Initialize takes its own
/// --benchmark_* flags out of argv (its --help prints `app`'s help and its flags), then `app`
/// reads the rest (options::parse: a mistake exits 2 naming the option).
inline void parse(CLI::App& app, int& argc, char** argv) {
  detail::help_app() = &app;
  benchmark::Initialize(&argc, argv, &detail::print_help);
  options::parse(app, argc, argv);
}

/// Google Benchmark's tabular console output, keeping each benchmark's counters by name.
class keeping_reporter : public benchmark::ConsoleReporter {
 public:
  keeping_reporter() : benchmark::ConsoleReporter(OO_Tabular) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    benchmark::ConsoleReporter::ReportRuns(runs);
    for (const auto& r : runs)
      if (r.run_type == Run::RT_Iteration && !r.error_occurred)
        for (const auto& [k, v] : r.counters) kept[r.benchmark_name()][k] = v.value;
  }
  /// The counter `key` of the benchmark `name` (or of the first one whose name starts with
  /// "name/"), if it ran.
  bool find(const std::string& name, const char* key, double& v) const {
    for (const auto& [n, cs] : kept)
      if (n == name || n.rfind(name + "/", 0) == 0) {
        const auto it = cs.find(key);
        if (it == cs.end()) return false;
        v = it->second;
        return true;
      }
    return false;
  }
  std::map<std::string, std::map<std::string, double>> kept;
};

}  // namespace rayprobe::bench
