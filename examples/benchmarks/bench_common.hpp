#pragma once
// What the Google Benchmark programs share: comma lists, SPD scene specs ("balls:4", or a bare
// name for the paper's size), and a console reporter that keeps each benchmark's counters for the
// summary table a program prints after the run.

#include <benchmark/benchmark.h>

#include <rayprobe/probe/error.hpp>
#include <rayprobe/scene/spd/spd.hpp>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

namespace rayprobe::bench {

/// The non-empty items of a `sep`-separated list.
inline std::vector<std::string> split(const std::string& s, char sep = ',') {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

/// Whether `arg` is "--name=VALUE"; if so, VALUE goes to `value`.
inline bool option_value(const std::string& arg, const char* name, std::string& value) {
  const std::string p = std::string("--") + name + "=";
  if (arg.rfind(p, 0) != 0) return false;
  value = arg.substr(p.size());
  return true;
}

/// The whole number `v` given for option --name, which must lie in lo..hi; otherwise prints why
/// and the usage on standard error and exits with 2 (a command-line mistake).
inline int number(const std::string& v, const char* name, int lo, int hi, const char* program,
                  const char* usage) {
  char* end = nullptr;
  const long n = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end || n < lo || n > hi) {
    std::fprintf(stderr, "%s: --%s must be a whole number in %d..%d, got '%s'\n%s", program, name,
                 lo, hi, v.c_str(), usage);
    std::exit(2);
  }
  return static_cast<int>(n);
}

/// An SPD scene named by a spec "name[:size]".
struct scene_spec {
  std::string name;
  int size = 0;
  std::string text() const { return name + ":" + std::to_string(size); }
};

/// Parses "tetra:6" or "tetra" (the paper's size); usage_error naming `program` for an unknown
/// scene or a size that is not a whole number in 1..64.
inline scene_spec parse_scene(const std::string& spec, const char* program) {
  const auto colon = spec.find(':');
  scene_spec s;
  s.name = spec.substr(0, colon);
  for (const auto& e : scene::spd::catalogue())
    if (s.name == e.name) s.size = e.paper_size;
  if (s.size == 0) RAYPROBE_THROW(usage_error(program, "unknown SPD scene '" + s.name + "'"));
  if (colon != std::string::npos) {
    const std::string v = spec.substr(colon + 1);
    char* end = nullptr;
    const long n = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end || n < 1 || n > 64)
      RAYPROBE_THROW(usage_error(program, "size '" + v + "' of '" + spec + "' is not a whole number in 1..64"));
    s.size = static_cast<int>(n);
  }
  return s;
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
