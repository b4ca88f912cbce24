#pragma once
// Helpers of the benchmark tests: running registered benchmarks in-process with a reporter that
// keeps the runs, or with Google Benchmark's JSON reporter writing to a string.

#include <benchmark/benchmark.h>
#include <rayprobe/benchmark/benchmark.hpp>

#include <sstream>
#include <string>
#include <vector>

namespace bench_test {

/// Keeps every run it is given.
class keeping_reporter : public benchmark::BenchmarkReporter {
 public:
  bool ReportContext(const Context&) override { return true; }
  void ReportRuns(const std::vector<Run>& runs) override {
    kept.insert(kept.end(), runs.begin(), runs.end());
  }
  std::vector<Run> kept;
};

/// Runs the benchmarks whose names match the regular expression; their runs.
inline std::vector<benchmark::BenchmarkReporter::Run> run(const std::string& filter) {
  keeping_reporter r;
  benchmark::RunSpecifiedBenchmarks(&r, filter);
  return r.kept;
}

/// Runs the benchmarks matching filter with Google Benchmark's own JSON reporter; the JSON text.
inline std::string run_json(const std::string& filter) {
  std::ostringstream out, err;
  benchmark::JSONReporter json;
  json.SetOutputStream(&out);
  json.SetErrorStream(&err);
  benchmark::RunSpecifiedBenchmarks(&json, filter);
  return out.str();
}

/// A row with every kind of figure: values, spreads, estimators, flags, undefined and n/o.
inline rayprobe::minimum_test_output synthetic_row(const std::string& scene, const std::string& rsa,
                                                   double tr) {
  using rayprobe::figure;
  rayprobe::minimum_test_output r;
  r.scene = scene;
  r.rsa = rsa;
  r.N = figure::of(100);
  r.NRAYS = figure::of(5000);
  r.rSI = figure::of(0.4321);
  r.NG = figure::of(15);
  r.NE = figure::of(16);
  r.NEE = figure::of(3);
  r.NER = figure::not_observable("the RSA does not expose | its references");
  r.rITM = figure::undefined("no query hits an object");
  r.NTS = figure::of(7.123456789);
  r.NETS = figure::of(2.5);
  r.NEETS = figure::of(0.25);
  r.TB = figure::of_samples({0.001}, "wall");
  r.TR = figure::of_samples({tr, tr * 1.1, tr * 0.9}, "wall");
  r.TR.with_flag("spread CV 10.0% over 3 repeats exceeds 5.0%: too uncertain to rank");
  r.TMIN_RSA = figure::of_samples({1e-4, 1.1e-4, 0.9e-4}, "per-call");
  r.TAPP = figure::of_samples({2e-3, 2.1e-3, 1.9e-3}, "per-call");
  r.YAPP = figure::of_samples({20, 19, 21}, "per-call");
  r.YRUN = figure::of_samples({(tr - 2e-3) / 1e-4, 80, 90}, "per-call");
  r.YRAT = figure::undefined("T_IT not measured");
  rayprobe::counts c;
  c[rayprobe::counter::primary_issued] = 4000;
  c[rayprobe::counter::primary_hit] = 2000;
  c[rayprobe::counter::shadow_issued] = 1000;
  c[rayprobe::counter::shadow_hit] = 160;
  c[rayprobe::counter::tests] = 9000;
  c[rayprobe::counter::successes] = 2500;
  c[rayprobe::counter::steps] = 35617;
  r.invariants = c;
  r.events["tir"] = 7;
  r.notes.push_back("TP synthetic, 1 thread(s)");
  return r;
}

}  // namespace bench_test
