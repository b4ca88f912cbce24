// The SPD scenes × the reference RSAs as Google Benchmark benchmarks: one benchmark per cell runs
// the SPD experiment (tp/experiment.hpp) and carries its row of the minimum test output as
// counters and label (rayprobe/benchmark/benchmark.hpp). Small sizes by default so a run takes about a
// minute; rayprobe_gbench_table turns its --benchmark_out file into the paper-style table.
//
//   rayprobe_gbench --benchmark_out=spd.json [--scenes=tetra:3,balls:2] [--rsa=grid:rule=woo,D=1]
//                   [--rsa=kdtree] [--resolution=128] [--repeats=3] [--threads=1]
//                   [--estimator=per-call] [Google Benchmark flags]

#include <rayprobe/method/machine.hpp>
#include <rayprobe/benchmark/benchmark.hpp>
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

const char* usage =
    "usage: rayprobe_gbench [--scenes=LIST] [--rsa=SPEC]... [--resolution=N] [--repeats=N]\n"
    "                       [--threads=N] [--estimator=E] [--tit-estimator=E] [Google Benchmark flags]\n"
    "  --scenes      SPD scenes name:size, comma-separated (default: every scene at a small size)\n"
    "  --rsa         an RSA spec, e.g. grid:rule=woo,D=1 (repeatable; default grid:rule=woo,D=1,\n"
    "                kdtree and bvh); specs of one RSA are its settings in the matrix\n"
    "  --resolution  pixels across the image (default 256; the SPD's is 512)\n"
    "  --repeats     timed runs and replays per cell (default 3)\n"
    "  --threads     threads of the testing procedure (default 1)\n"
    "  --estimator   TMIN_RSA estimator: per-call, sampled:K, batch, difference (default per-call)\n"
    "  --tit-estimator  T_IT estimator: per-call (default) or cost-model\n";

// Small size factors of the ten SPD scenes (the paper's are 4 4 4 12 6 7 2 12 6 11).
const char* default_scenes = "balls:2,gears:2,jacks:2,lattice:4,mount:4,rings:3,sombrero:1,teapot:6,tetra:4,tree:6";


int read_number(const std::string& v, const char* name, int lo, int hi) {
  return bench::number(v, name, lo, hi, "rayprobe_gbench", usage);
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
      const bench::scene_spec parsed = bench::parse_scene(spec, "rayprobe_gbench");
      auto n = std::make_shared<entry>();
      n->s = scene::spd::generate(parsed.name, parsed.size);
      n->prepared = std::make_shared<const scene::prepared_scene>(n->s);
      e = n;
    }
    return e;
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  std::string scenes = default_scenes;
  std::vector<std::string> rsas;
  tp::experiment_settings st;
  std::string estimator = "batch", tit = "per-call";
  st.tp.resolution = 256;
  st.repeats = 3;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    std::string v;
    if (a == "--help" || a == "-h") {
      std::printf("%s", usage);
      return 0;
    }
    if (bench::option_value(a, "scenes", v)) scenes = v;
    else if (bench::option_value(a, "rsa", v)) rsas.push_back(v);
    else if (bench::option_value(a, "resolution", v)) st.tp.resolution = read_number(v, "resolution", 1, 16384);
    else if (bench::option_value(a, "repeats", v)) st.repeats = read_number(v, "repeats", 1, 1000);
    else if (bench::option_value(a, "threads", v)) st.tp.threads = static_cast<unsigned>(read_number(v, "threads", 0, 256));
    else if (bench::option_value(a, "estimator", v)) estimator = v;
    else if (bench::option_value(a, "tit-estimator", v)) tit = v;
    else {
      std::fprintf(stderr, "rayprobe_gbench: unknown argument '%s'\n%s", a.c_str(), usage);
      return 2;
    }
  }
  if (rsas.empty()) rsas = {"grid:rule=woo,D=1", "kdtree", "bvh"};

  gbench::matrix m;
  try {
    st.estimator = tp::parse_spd_tmin_estimator(estimator);
    st.t_it = parse_t_it_estimator(tit);
    for (const auto& s : bench::split(scenes)) {
      bench::parse_scene(s, "rayprobe_gbench");  // an unknown scene or a bad size fails here
      m.scenes.push_back(s);
    }
    for (const auto& spec : rsas) {  // specs of one RSA become its settings
      const auto colon = spec.find(':');
      const std::string name = spec.substr(0, colon);
      const std::string setting = colon == std::string::npos ? "" : spec.substr(colon + 1);
      gbench::rsa_entry* e = nullptr;
      for (auto& r : m.rsas)
        if (r.rsa == name) e = &r;
      if (e) e->settings.push_back(setting);
      else m.rsas.push_back({name, {setting}});
    }
  } catch (const rayprobe::error& e) {
    std::fprintf(stderr, "%s\n%s", e.what(), usage);
    return 2;
  }
  if (m.scenes.empty()) {
    std::fprintf(stderr, "rayprobe_gbench: no scenes\n%s", usage);
    return 2;
  }

  benchmark::AddCustomContext("testing procedure",
                              "SPD ray tracer: corner rays, depth 5, Whitted shading");
  benchmark::AddCustomContext("resolution", std::to_string(st.tp.resolution) +
                                                (st.tp.resolution == 512 ? "" : " (not the SPD's 512)"));
  benchmark::AddCustomContext("threads", std::to_string(st.tp.threads == 0 ? std::thread::hardware_concurrency()
                                                                           : st.tp.threads));
  benchmark::AddCustomContext("repeats", std::to_string(st.repeats) + " timed runs and " +
                                             std::to_string(st.repeats) + " replays per cell (medians)");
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
