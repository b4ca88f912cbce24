// Cost of rayprobe's hooks in a tight traversal-like loop: hooks compiled out, hooks on
// (thread-local counting, committed once per query), hooks switched off at run time (one thread:
// the switch is the program's, so two benchmark threads could not hold it differently), and a
// baseline that counts into shared atomics as Embree's statistics counters do — on 1 and 2 threads,
// with the ratios to the compiled-out loop printed from the same run.
#undef RAYPROBE_ENABLE
#define RAYPROBE_ENABLE 1
#include "bench_hooks_work.hpp"

#include <benchmark/benchmark.h>
#include <rayprobe/probe/counters.hpp>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace bench {
float run_off(const work& w, std::uint32_t first, std::uint32_t n);

float run_on(const work& w, std::uint32_t first, std::uint32_t n) {
  float acc = 0;
  for (std::uint32_t q = first; q < first + n; ++q) acc += query<mode::hooks>(w, q);
  return acc;
}
// The same hooked loop with the run-time switch off: a probe's timed run.
float run_switched_off(const work& w, std::uint32_t first, std::uint32_t n) {
  rayprobe::set_hooks_active(false);
  float acc = 0;
  for (std::uint32_t q = first; q < first + n; ++q) acc += query<mode::hooks>(w, q);
  rayprobe::set_hooks_active(true);
  return acc;
}
float run_atomic(const work& w, std::uint32_t first, std::uint32_t n) {
  float acc = 0;
  for (std::uint32_t q = first; q < first + n; ++q) acc += query<mode::atomics>(w, q);
  return acc;
}
}  // namespace bench

namespace {
const bench::work& the_work() {
  static const bench::work w = bench::make_work();
  return w;
}
constexpr std::uint32_t batch = 1024;

template <float (*Run)(const bench::work&, std::uint32_t, std::uint32_t)>
void BM_loop(benchmark::State& state) {
  const auto& w = the_work();
  std::uint32_t q = static_cast<std::uint32_t>(state.thread_index()) * 7919u;
  for (auto _ : state) {
    benchmark::DoNotOptimize(Run(w, q, batch));
    q += batch;
  }
  state.SetItemsProcessed(state.iterations() * batch);
  state.counters["steps/query"] = w.depth + 1;
}
}  // namespace

BENCHMARK_TEMPLATE(BM_loop, bench::run_off)->Name("hooks_off")->Threads(1)->Threads(2);
BENCHMARK_TEMPLATE(BM_loop, bench::run_on)->Name("hooks_on")->Threads(1)->Threads(2);
BENCHMARK_TEMPLATE(BM_loop, bench::run_switched_off)->Name("hooks_switched_off")->Threads(1);
BENCHMARK_TEMPLATE(BM_loop, bench::run_atomic)->Name("shared_atomics")->Threads(1)->Threads(2);

namespace {
// Keeps the reported time per query of every run to print the ratios at the end.
class ratio_reporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const auto& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.error_occurred) continue;
      // CPU time per iteration (one batch of queries) of a thread -> ns per query
      const double ns = r.GetAdjustedCPUTime() / batch;
      times[r.benchmark_name()] = ns;
    }
  }
  std::map<std::string, double> times;
};
}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  ratio_reporter rep;
  benchmark::RunSpecifiedBenchmarks(&rep);
  benchmark::Shutdown();
  std::printf("\nCPU ns per query (per thread) and ratio to hooks compiled out, same run:\n");
  for (const char* threads : {"threads:1", "threads:2"}) {
    const std::string off = std::string("hooks_off/") + threads;
    if (!rep.times.count(off)) continue;
    const double base = rep.times[off];
    for (const char* v : {"hooks_off", "hooks_on", "hooks_switched_off", "shared_atomics"}) {
      const std::string key = std::string(v) + "/" + threads;
      if (rep.times.count(key))
        std::printf("  %-16s %-10s %8.2f ns  x%.3f\n", v, threads, rep.times[key],
                    rep.times[key] / base);
    }
  }
  // The counts of the hooked loop are exact: one commit per query.
  const auto c = rayprobe::totals();
  std::printf("hooked queries counted: %llu, steps per query: %.2f\n",
              static_cast<unsigned long long>(c.queries()),
              c.queries() ? static_cast<double>(c[rayprobe::counter::steps]) /
                                static_cast<double>(c.queries())
                          : 0.0);
  return 0;
}
