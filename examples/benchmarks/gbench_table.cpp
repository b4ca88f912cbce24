// Converts a Google Benchmark --benchmark_out file of a rayprobe matrix (rayprobe_gbench, or any
// program registering through rayprobe/benchmark/benchmark.hpp) back to rows of the minimum test
// output and prints the paper-style table, then the performance model's costs fitted per RSA (eq.
// 1).
//
//   rayprobe_gbench_table spd.json [--markdown | --format text|markdown|csv|json|latex] [--no-fit]

#include <rayprobe/benchmark/benchmark.hpp>
#include <rayprobe/method/performance_model.hpp>
#include <rayprobe/method/report.hpp>

#include "common/options.hpp"

#include <cstdio>
#include <iostream>
#include <map>
#include <string>
#include <vector>

namespace {
void print_fit(const std::string& rsa, const rayprobe::cost_fit& f) {
  if (!f.valid()) {
    std::printf("%s: no cost fit (%s)\n", rsa.c_str(), f.why_not.c_str());
    return;
  }
  if (f.model == "eq. 2")
    std::printf("%s: %s fit C_succ = %.2f ns, C_fail = %.2f ns, C_TS = %.2f ns", rsa.c_str(),
                f.model.c_str(), f.C_succ * 1e9, f.C_fail * 1e9, f.C_TS * 1e9);
  else
    std::printf("%s: %s fit C_IT = %.2f ns, C_TS = %.2f ns", rsa.c_str(), f.model.c_str(),
                f.C_IT * 1e9, f.C_TS * 1e9);
  std::printf("; largest TR error %.1f%% (TR noise %.1f%%) over %zu scenes\n",
              f.max_abs_error * 100, f.noise * 100, f.scenes.size());
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app(
      "Converts a Google Benchmark --benchmark_out file of a rayprobe matrix (rayprobe_gbench, or\n"
      "any program registering through rayprobe/benchmark/benchmark.hpp) back to rows of the\n"
      "minimum test output and prints the paper-style table, then the performance model's costs\n"
      "fitted per RSA (eq. 1).\n",
      "rayprobe_gbench_table");
  std::string file;
  rayprobe::output_format f = rayprobe::output_format::text;
  bool fit = true;
  app.add_option("file", file, "the --benchmark_out file (JSON)")
      ->required()
      ->type_name("FILE.json");
  rayprobe::options::add_format(app, f, "how the table is printed");
  app.add_flag_callback(
      "--markdown", [&f] { f = rayprobe::output_format::markdown; },
      "the same as --format markdown");
  app.add_flag_callback(
      "--no-fit", [&fit] { fit = false; },
      "print the table only, without the performance model's fit");
  rayprobe::options::parse(app, argc, argv);
  try {
    const rayprobe::gbench::conversion c = rayprobe::gbench::read_benchmark_json(file);
    for (const auto& e : c.failed) std::fprintf(stderr, "failed: %s\n", e.c_str());
    if (!c.ignored.empty())
      std::fprintf(stderr, "%zu benchmark(s) are not matrix cells and are left out\n",
                   c.ignored.size());
    rayprobe::render(std::cout, c.table, f);
    const bool structured = f == rayprobe::output_format::json || f == rayprobe::output_format::csv;
    if (fit && !structured) {
      std::map<std::string, std::vector<rayprobe::minimum_test_output>> by_rsa;
      std::vector<std::string> order;
      for (std::size_t i = 0; i < c.table.rows.size(); ++i) {  // by the RSA spec of the cell
        const auto& r = c.table.rows[i];
        const std::string& key = c.specs[i].empty() ? r.rsa : c.specs[i];
        if (!by_rsa.count(key)) order.push_back(key);
        by_rsa[key].push_back(r);
      }
      std::printf(
          "\nPerformance model (eq. 1, performance_model.hpp), fitted to the rows of each RSA "
          "spec:\n");
      for (const auto& rsa : order) print_fit(rsa, rayprobe::fit_costs(by_rsa[rsa]));
    }
    return c.failed.empty() ? 0 : 1;
  } catch (const rayprobe::error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
