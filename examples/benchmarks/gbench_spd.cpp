// The SPD scenes × the reference RSAs as Google Benchmark benchmarks: one benchmark per cell runs
// the SPD experiment (tp/experiment.hpp) and carries its row of the minimum test output as
// counters and label (rayprobe/benchmark/benchmark.hpp). Small sizes by default so a run takes
// about a minute; rayprobe_gbench_table turns its --benchmark_out file into the paper-style table.
//
//   rayprobe_gbench --benchmark_out=spd.json [--scenes=tetra:3,balls:2] [--rsa=grid:rule=woo,D=1]
//                   [--rsa=kdtree] [--resolution=128] [--repeats=3] [--threads=1]
//                   [--estimator=per-call] [Google Benchmark flags]

#include <rayprobe/benchmark/benchmark.hpp>
#include <rayprobe/method/machine.hpp>
#include <rayprobe/scene/prepared.hpp>
#include <rayprobe/scene/spd/spd.hpp>
#include <rayprobe/tp/experiment.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "bench_common.hpp"

namespace {

using namespace rayprobe;

// Accepts what `check` accepts; its message otherwise.
template <class Check>
CLI::Validator checked_by(Check check, const char* name) {
  return CLI::Validator(
      [check](std::string& v) -> std::string {
        try {
          check(v);
          return {};
        } catch (const rayprobe::error& e) {
          return e.what();
        }
      },
      name);
}

using rayprobe::cpu_model;

// Scenes generated once and shared by every cell of the scene.
struct scene_cache {
  struct entry {
    scene::scene s;
    std::shared_ptr<const scene::prepared_scene> prepared;
  };
  std::mutex m;
  std::map<std::string, std::shared_ptr<entry>> scenes;

  std::shared_ptr<entry> get(const std::string& spec) {
    std::lock_guard<std::mutex> lock(m);
    auto& e = scenes[spec];
    if (!e) {
      auto n = std::make_shared<entry>();
      n->s = scene::spd::generate(scene::spd::parse_sized_name(spec, "rayprobe_gbench"));
      n->prepared = std::make_shared<const scene::prepared_scene>(n->s);
      e = n;
    }
    return e;
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app(
      "The SPD scenes x the reference RSAs as Google Benchmark benchmarks: one benchmark per cell\n"
      "runs the SPD experiment and carries its row of the minimum test output as counters and\n"
      "label. Small sizes by default so a run takes about a minute; rayprobe_gbench_table turns\n"
      "its --benchmark_out file into the paper-style table.\n",
      "rayprobe_gbench");
  std::vector<std::string> scenes;
  std::vector<std::string> rsas;
  tp::experiment_settings st;
  std::string estimator = "batch", tit = "per-call";
  st.tp.resolution = 256;
  st.repeats = 3;
  options::add_scenes(
      app, scenes, "SPD scenes name:size, comma-separated (default: every scene at a small size)")
      ->default_str(CLI::detail::join(bench::small_scenes()));
  options::add_rsas(app, rsas,
                    "an RSA spec, e.g. grid:rule=woo,D=1 (repeatable; default grid:rule=woo,D=1,\n"
                    "kdtree and bvh); specs of one RSA are its settings in the matrix");
  options::add_resolution(app, st.tp.resolution, "pixels across the image (the SPD's is 512)");
  options::add_repeats(app, st.repeats, "timed runs and replays per cell", 1, 1000);
  options::add_threads(app, st.tp.threads,
                       "threads of the testing procedure (0: the hardware's count)")
      ->capture_default_str();
  app.add_option("--estimator", estimator,
                 "TMIN_RSA estimator: per-call, sampled:K, batch, difference")
      ->check(checked_by([](const std::string& v) { (void)tp::parse_spd_tmin_estimator(v); }, "E"))
      ->capture_default_str();
  app.add_option("--tit-estimator", tit, "T_IT estimator: per-call or cost-model")
      ->check(checked_by([](const std::string& v) { (void)parse_t_it_estimator(v); }, "E"))
      ->capture_default_str();
  bench::parse(app, argc, argv);
  st.estimator = tp::parse_spd_tmin_estimator(estimator);
  st.t_it = parse_t_it_estimator(tit);
  if (scenes.empty()) scenes = bench::small_scenes();
  if (rsas.empty()) rsas = {"grid:rule=woo,D=1", "kdtree", "bvh"};

  gbench::matrix m;
  m.scenes = scenes;
  for (const auto& spec : rsas) {  // specs of one RSA become its settings
    const auto colon = spec.find(':');
    const std::string name = spec.substr(0, colon);
    const std::string setting = colon == std::string::npos ? "" : spec.substr(colon + 1);
    gbench::rsa_entry* e = nullptr;
    for (auto& r : m.rsas)
      if (r.rsa == name) e = &r;
    if (e)
      e->settings.push_back(setting);
    else
      m.rsas.push_back({name, {setting}});
  }

  benchmark::AddCustomContext("testing procedure",
                              "SPD ray tracer: corner rays, depth 5, Whitted shading");
  benchmark::AddCustomContext(
      "resolution",
      std::to_string(st.tp.resolution) + (st.tp.resolution == 512 ? "" : " (not the SPD's 512)"));
  benchmark::AddCustomContext(
      "threads",
      std::to_string(st.tp.threads == 0 ? std::thread::hardware_concurrency() : st.tp.threads));
  benchmark::AddCustomContext("repeats", std::to_string(st.repeats) + " timed runs and " +
                                             std::to_string(st.repeats) +
                                             " replays per cell (medians)");
  benchmark::AddCustomContext("TR, TB", "wall clock (steady_clock) around the run / the build");
  benchmark::AddCustomContext("TMIN_RSA", name(st.estimator));
  benchmark::AddCustomContext("T_IT (YRAT)", tp::t_it_estimator_text(st.t_it));
  benchmark::AddCustomContext("shadow replays", tp::occluder_text(st.nearest_occluder));
  benchmark::AddCustomContext("machine", cpu_model());
  benchmark::AddCustomContext("compiler", rayprobe::compiler_text());
#ifdef NDEBUG
  benchmark::AddCustomContext("build", "optimised (NDEBUG)");
#else
  benchmark::AddCustomContext("build", "without NDEBUG: times are not representative");
#endif

  auto cache = std::make_shared<scene_cache>();
  gbench::register_matrix(m, [cache, st](const gbench::cell& c) {
    const auto e = cache->get(c.scene);
    return tp::run_spd_experiment(e->s, e->prepared, c.spec(), st).row;
  });
  gbench::console_reporter console;
  benchmark::RunSpecifiedBenchmarks(&console);
  benchmark::Shutdown();
  return 0;
}
