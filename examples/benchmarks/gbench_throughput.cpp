// Build and trace throughput of the reference RSAs on the SPD scenes, as Google Benchmark
// benchmarks:
//  * build/<rsa>/<scene>: the RSA's build over the prepared scene (TB), objects per second;
//  * trace/<rsa>/<scene>/threads:<T>: the SPD testing procedure (512 × 512 corner rays, depth 5)
//    with T worker threads over the RSA with its counters compiled out, queries per second.
// Times are wall-clock (steady clock) around the build and around the run, given to Google
// Benchmark as manual time; each benchmark runs --runs times, a build benchmark after one
// untimed build. After the run a Markdown table puts the thread counts side by side.
//
//   rayprobe_gbench_throughput [--scenes=LIST] [--rsa=SPEC]... [--threads=1,2] [--runs=N]
//                              [--resolution=N] [Google Benchmark flags]

#include <rayprobe/method/machine.hpp>
#include <rayprobe/rsa/registry.hpp>
#include <rayprobe/scene/prepared.hpp>
#include <rayprobe/scene/spd/spd.hpp>
#include <rayprobe/tp/spd_tracer.hpp>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "bench_common.hpp"

namespace {

using namespace rayprobe;

// The scene and the RSA the benchmarks are on: benchmarks run in the order registered (scene by
// scene, RSA by RSA), so one of each is kept and replaced when the next one is asked for.
struct workbench {
  std::string scene_key, rsa_key;
  scene::scene s;
  std::shared_ptr<const scene::prepared_scene> prepared;
  rsa::built_rsa built;

  void use_scene(const scene::spd::sized_name& spec) {
    if (scene_key == spec.text()) return;
    built = {};
    rsa_key.clear();
    s = scene::spd::generate(spec);
    prepared = std::make_shared<const scene::prepared_scene>(s);
    scene_key = spec.text();
  }
  // The RSA built anew (and kept for the traces).
  double build(const std::string& rsa) {
    built = {};
    built = rsa::build(rsa, prepared, &s);
    rsa_key = rsa;
    return built.build_seconds;
  }
  const rsa::shooter& shooter(const std::string& rsa) {
    if (rsa_key != rsa) build(rsa);
    return *built.timed;
  }
};

workbench bench_state;
int resolution = 0;

void bm_build(benchmark::State& state, scene::spd::sized_name spec, std::string rsa) {
  try {
    bench_state.use_scene(spec);
    // Once untimed: the timed builds then run in memory the process already has, whichever RSA
    // ran before (new pages cost the first RSA built on a scene a page fault each).
    bench_state.build(rsa);
    for (auto _ : state) state.SetIterationTime(bench_state.build(rsa));
  } catch (const rayprobe::error& e) {
    state.SkipWithError(e.what());
    return;
  }
  const double n = static_cast<double>(bench_state.s.objects.size());
  using C = benchmark::Counter;
  state.counters["N"] = n;
  state.counters["objects/s"] = C(n * static_cast<double>(state.iterations()), C::kIsRate);
  state.SetLabel(bench_state.built.name);
}

void bm_trace(benchmark::State& state, scene::spd::sized_name spec, std::string rsa, int threads) {
  std::uint64_t queries = 0;
  try {
    bench_state.use_scene(spec);
    const rsa::shooter& sh = bench_state.shooter(rsa);
    tp::spd_settings st;
    st.resolution = resolution;
    st.threads = static_cast<unsigned>(threads);
    st.make_image = false;
    for (auto _ : state) {
      const tp::spd_result r = tp::trace_spd(bench_state.s, sh, st);
      state.SetIterationTime(r.seconds);
      queries = r.counts.total();
    }
  } catch (const rayprobe::error& e) {
    state.SkipWithError(e.what());
    return;
  }
  using C = benchmark::Counter;
  state.counters["queries"] = static_cast<double>(queries);
  state.counters["queries/s"] =
      C(static_cast<double>(queries) * static_cast<double>(state.iterations()), C::kIsRate);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app(
      "Build and trace throughput of the reference RSAs on the SPD scenes, as Google Benchmark\n"
      "benchmarks: build/<rsa>/<scene>, the RSA's build over the prepared scene (TB), objects per\n"
      "second; trace/<rsa>/<scene>/threads:<T>, the SPD testing procedure (corner rays, depth 5)\n"
      "with T worker threads over the RSA with its counters compiled out, queries per second.\n"
      "Times are wall-clock around the build and around the run; each benchmark runs --runs\n"
      "times. After the run a Markdown table puts the thread counts side by side.\n",
      "rayprobe_gbench_throughput");
  std::vector<std::string> scene_specs, rsas;
  std::vector<int> threads = {1, 2};
  int runs = 3;
  options::add_scenes(
      app, scene_specs,
      "SPD scenes name[:size], comma-separated (default: the ten at the paper's sizes)");
  options::add_rsas(app, rsas,
                    "an RSA spec (repeatable; default grid:rule=woo,D=1, kdtree and bvh)");
  app.add_option("--threads", threads,
                 "worker thread counts of the testing procedure, comma-separated")
      ->delimiter(',')
      ->allow_extra_args(false)
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  app.add_option("--runs", runs, "builds and traces per benchmark")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  options::add_resolution(app, resolution,
                          "pixels across the image (default: the scene's view, 512 for the SPD)")
      ->default_str("");
  bench::parse(app, argc, argv);
  if (rsas.empty()) rsas = {"grid:rule=woo,D=1", "kdtree", "bvh"};
  const std::vector<scene::spd::sized_name> specs = options::sized_scenes(scene_specs);

  for (const auto& spec : specs)
    for (const auto& r : rsas) {
      benchmark::RegisterBenchmark(("build/" + r + "/" + spec.text()).c_str(), bm_build, spec, r)
          ->UseManualTime()
          ->Iterations(runs)
          ->Unit(benchmark::kMillisecond);
      for (int t : threads)
        benchmark::RegisterBenchmark(
            ("trace/" + r + "/" + spec.text() + "/threads:" + std::to_string(t)).c_str(), bm_trace,
            spec, r, t)
            ->UseManualTime()
            ->Iterations(runs)
            ->Unit(benchmark::kMillisecond);
    }
  benchmark::AddCustomContext("testing procedure",
                              "SPD ray tracer, counters compiled out, no image");
  benchmark::AddCustomContext("time", "wall clock (steady_clock) around the build / the run");
  benchmark::AddCustomContext("builds", "each RSA built once untimed before its timed builds");
  benchmark::AddCustomContext("machine", rayprobe::cpu_model());
#ifndef NDEBUG
  benchmark::AddCustomContext("build", "without NDEBUG: times are not representative");
#endif

  bench::keeping_reporter rep;
  benchmark::RunSpecifiedBenchmarks(&rep);
  benchmark::Shutdown();

  std::printf("\n| scene | N | RSA | TB [ms] | build [Mobj/s] |");
  for (int t : threads) std::printf(" trace, %d thr. [Mq/s] |", t);
  if (threads.size() > 1) std::printf(" %d/%d |", threads.back(), threads.front());
  std::printf("\n|---|---|---|---|---|");
  for (std::size_t i = 0; i < threads.size() + (threads.size() > 1); ++i) std::printf("---|");
  std::printf("\n");
  for (const auto& spec : specs)
    for (const auto& r : rsas) {
      const std::string b = "build/" + r + "/" + spec.text();
      double n = 0, rate = 0;
      if (!rep.find(b, "N", n) || !rep.find(b, "objects/s", rate)) continue;
      std::printf("| %s | %.0f | %s | %.2f | %.3f |", spec.text().c_str(), n, r.c_str(),
                  rate > 0 ? 1e3 * n / rate : 0.0, rate * 1e-6);
      double first = 0, last = 0;
      for (int t : threads) {
        double q = 0;
        const bool ok = rep.find("trace/" + r + "/" + spec.text() + "/threads:" + std::to_string(t),
                                 "queries/s", q);
        if (ok)
          std::printf(" %.3f |", q * 1e-6);
        else
          std::printf(" - |");
        if (t == threads.front()) first = q;
        last = q;
      }
      if (threads.size() > 1) {
        if (first > 0 && last > 0)
          std::printf(" %.2f |", last / first);
        else
          std::printf(" - |");
      }
      std::printf("\n");
    }
  return 0;
}
