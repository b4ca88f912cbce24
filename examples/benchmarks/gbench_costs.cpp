// Micro-benchmarks of the performance model's costs (eq. 1 and 2, performance_model.hpp), measured
// directly to set beside the ones fit_costs() estimates from runs:
//  * C_succ and C_fail: seconds per successful / failed intersection test of each primitive kind
//    (sphere, cylinder, cone, polygon = a quad, triangle, patch = a smooth-shaded triangle), as
//    the reference RSAs call them (prepared_scene::intersect, closest hit with normals), on 4096
//    (object, ray) pairs that all succeed or all fail;
//  * C_TS: per traversal step of each reference RSA on each scene: the time of a batch of seeded
//    random closest-hit queries (tp/random_rays.hpp) minus its tests costed at the scene's C_succ
//    and C_fail (re-timed on the batch's own rays: each hit ray against the object it hits, and
//    against other objects it misses), divided by the batch's counted steps. Per-query overhead
//    (the virtual call, the ray's clipping to the scene box) is thereby part of C_TS.
// Times are this program's own reads of the thread's CPU clock around the benchmark loop, per
// thread (counters averaged over threads), not Google Benchmark's rates.
//
//   rayprobe_gbench_costs [--scenes=LIST] [--rsa=SPEC]... [--rays=N] [--bench-threads=N]
//                         [Google Benchmark flags]

#include <rayprobe/benchmark/benchmark.hpp>
#include <rayprobe/probe/clock.hpp>
#include <rayprobe/probe/counters.hpp>
#include <rayprobe/rsa/registry.hpp>
#include <rayprobe/scene/prepared.hpp>
#include <rayprobe/scene/spd/spd.hpp>
#include <rayprobe/tp/random_rays.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "bench_common.hpp"

namespace {

using namespace rayprobe;
using scene::vec3;

// SplitMix64 numbers in [0, 1).
struct rng {
  std::uint64_t s;
  double next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }
  vec3 unit() {
    const double z = 2 * next() - 1, phi = 6.283185307179586 * next();
    const double r = std::sqrt(std::fmax(0.0, 1 - z * z));
    return vec3(r * std::cos(phi), r * std::sin(phi), z);
  }
};

using pair_list = std::vector<std::pair<std::uint32_t, scene::ray>>;

// 256 objects of one kind on a 8 × 8 × 4 lattice, with per-object size and orientation.
scene::scene primitive_scene(const std::string& kind, rng& g) {
  scene::scene s;
  s.name = kind;
  s.materials.push_back({});
  for (int i = 0; i < 256; ++i) {
    const vec3 c(4.0 * (i % 8), 4.0 * ((i / 8) % 8), 4.0 * (i / 64));
    const double size = 0.5 + 0.5 * g.next();
    const vec3 a = g.unit(), b0 = glm::normalize(glm::cross(
                                 a, std::fabs(a.x) < 0.9 ? vec3(1, 0, 0) : vec3(0, 1, 0)));
    const vec3 b1 = glm::cross(a, b0);
    scene::object o;
    if (kind == "sphere") {
      o.geometry = scene::sphere{c, size};
    } else if (kind == "cylinder" || kind == "cone") {
      o.geometry = scene::cone{c - size * a, size * 0.6, c + size * a,
                               kind == "cone" ? size * 0.15 : size * 0.6};
    } else if (kind == "polygon") {
      o.geometry = scene::polygon{{c - size * b0 - size * b1, c + size * b0 - size * b1,
                                   c + size * b0 + size * b1, c - size * b0 + size * b1}};
    } else {
      const std::vector<vec3> v{c - size * b0 - size * b1, c + size * b0 - size * b1,
                                c + size * b1};
      if (kind == "triangle")
        o.geometry = scene::polygon{v};
      else
        o.geometry =
            scene::patch{v, {a, glm::normalize(a + 0.2 * b0), glm::normalize(a + 0.2 * b1)}};
    }
    s.objects.push_back(o);
  }
  return s;
}

// 4096 (object, ray) pairs whose tests all succeed (hits) or all fail: rays from 3 sizes away
// aimed at a point near the object's centre (succeed) or 2.5 sizes beside it (fail).
pair_list primitive_pairs(const scene::scene& s, const scene::prepared_scene& p, bool succeed,
                          rng& g) {
  pair_list out;
  for (std::uint64_t tries = 0; out.size() < 4096 && tries < 1000000; ++tries) {
    const auto id = static_cast<std::uint32_t>(tries % s.objects.size());
    const scene::aabb& b = p.bounds(id);
    const vec3 c = 0.5 * (b.lo + b.hi);
    const double size = 0.5 * glm::length(b.hi - b.lo);
    scene::ray r;
    r.origin = c + 3.0 * size * g.unit();
    vec3 target = c + (succeed ? 0.2 : 2.5) * size * g.unit();
    r.dir = glm::normalize(target - r.origin);
    scene::hit h;
    if (p.intersect(id, r, h) == succeed) out.emplace_back(id, r);
  }
  return out;
}

// Seconds of this thread's CPU time (the machine may be shared: wall time would count waiting).
double cpu_seconds() {
  return static_cast<double>(thread_cpu_clock::now()) * thread_cpu_clock::seconds_per_tick();
}

struct primitive_case {
  std::string kind;
  bool succeed;
  std::shared_ptr<scene::prepared_scene> prepared;
  pair_list pairs;
};

void bm_test(benchmark::State& state, const primitive_case* c) {
  if (c->pairs.size() < 4096) {
    state.SkipWithError("could not make 4096 pairs of the wanted outcome");
    return;
  }
  std::uint64_t sink = 0;
  const double t0 = cpu_seconds();
  for (auto _ : state) {
    for (const auto& [id, r] : c->pairs) {
      scene::hit h;
      sink += c->prepared->intersect(id, r, h);
    }
    benchmark::DoNotOptimize(sink);
  }
  const double s = (cpu_seconds() - t0);
  const double tests =
      static_cast<double>(state.iterations()) * static_cast<double>(c->pairs.size());
  state.counters[c->succeed ? "C_succ[ns]" : "C_fail[ns]"] =
      benchmark::Counter(s / tests * 1e9, benchmark::Counter::kAvgThreads);
  if (sink != (c->succeed ? static_cast<std::uint64_t>(tests) : 0))
    state.SkipWithError("a test changed its outcome");
}

// One RSA on one scene with a batch of random queries and its counted figures.
struct step_case {
  std::string rsa, scene_name;
  std::shared_ptr<const scene::scene> s;
  std::shared_ptr<const scene::prepared_scene> prepared;
  std::uint64_t rays = 0;
  bool ready = false;
  rsa::built_rsa built;
  std::vector<scene::ray> batch;
  counts counted;
  double c_succ = 0, c_fail = 0;  // seconds per test, this scene's mix on this batch's rays

  void prepare() {
    if (ready) return;
    built = rsa::build(rsa, prepared, s.get());
    for (std::uint64_t i = 0; i < rays; ++i)
      batch.push_back(tp::random_ray(prepared->scene_bounds(), 1, i));
    counts_since w;
    std::vector<std::pair<std::uint32_t, const scene::ray*>> succ, fail;
    const std::size_t n = prepared->size();
    for (std::uint32_t i = 0; i < batch.size(); ++i) {
      const rsa::closest_hit h =
          built.counted->closest(batch[i], query_kind::other, query_key{0, i});
      if (h.found()) succ.emplace_back(h.id, &batch[i]);
      if (n > 1) {
        const auto other = static_cast<std::uint32_t>((i * 2654435761ull) % n);
        scene::hit x;
        if (!prepared->intersect(other, batch[i], x)) fail.emplace_back(other, &batch[i]);
      }
    }
    counted = w.elapsed();
    auto time = [&](const std::vector<std::pair<std::uint32_t, const scene::ray*>>& v) {
      if (v.empty()) return 0.0;
      double best = 0;
      for (int pass = 0; pass < 5; ++pass) {
        std::uint64_t sink = 0;
        const double t0 = cpu_seconds();
        for (const auto& [id, r] : v) {
          scene::hit h;
          sink += prepared->intersect(id, *r, h);
        }
        benchmark::DoNotOptimize(sink);
        const double sec = (cpu_seconds() - t0);
        if (pass == 0 || sec < best) best = sec;
      }
      return best / static_cast<double>(v.size());
    };
    c_succ = time(succ);
    c_fail = time(fail);
    ready = true;
  }
};

void bm_step(benchmark::State& state, step_case* c) {
  if (state.thread_index() == 0) c->prepare();  // Google Benchmark starts threads together
  // Threads wait for thread 0's preparation at the first iteration's barrier.
  std::uint64_t sink = 0;
  double t0 = 0;
  bool started = false;
  for (auto _ : state) {
    if (!started) {
      t0 = cpu_seconds();
      started = true;
    }
    for (std::uint32_t i = 0; i < c->batch.size(); ++i)
      sink += c->built.timed->closest(c->batch[i], query_kind::other, query_key{0, i}).id;
    benchmark::DoNotOptimize(sink);
  }
  const double per_batch = (cpu_seconds() - t0) / static_cast<double>(state.iterations());
  const counts& k = c->counted;
  const double steps = static_cast<double>(k[counter::steps]);
  const double succ = static_cast<double>(k[counter::successes]);
  const double fail = static_cast<double>(k[counter::tests] - k[counter::successes]);
  const double q = static_cast<double>(c->batch.size());
  const double tests_time = succ * c->c_succ + fail * c->c_fail;
  using C = benchmark::Counter;
  state.counters["ns/query"] = C(per_batch / q * 1e9, C::kAvgThreads);
  state.counters["NTS"] = C(steps / q, C::kAvgThreads);
  state.counters["NIT"] = C(static_cast<double>(k[counter::tests]) / q, C::kAvgThreads);
  state.counters["C_succ[ns]"] = C(c->c_succ * 1e9, C::kAvgThreads);
  state.counters["C_fail[ns]"] = C(c->c_fail * 1e9, C::kAvgThreads);
  state.counters["tests%"] = C(per_batch > 0 ? 100 * tests_time / per_batch : 0, C::kAvgThreads);
  if (steps > 0)
    state.counters["C_TS[ns]"] = C((per_batch - tests_time) / steps * 1e9, C::kAvgThreads);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app(
      "Micro-benchmarks of the performance model's costs (eq. 1 and 2), measured directly to set\n"
      "beside the ones fit_costs() estimates from runs: C_succ and C_fail, seconds per successful\n"
      "/ failed intersection test of each primitive kind; C_TS, per traversal step of each RSA on\n"
      "each scene (a batch of seeded random closest-hit queries minus its tests costed at the\n"
      "scene's C_succ and C_fail, divided by the batch's counted steps). Times are this program's\n"
      "own reads of the thread's CPU clock, per thread (counters averaged over threads).\n",
      "rayprobe_gbench_costs");
  std::vector<std::string> scenes, rsas;
  int rays = 20000, threads = 1;
  options::add_scenes(app, scenes, "SPD scenes name:size for C_TS, comma-separated")
      ->default_str(CLI::detail::join(bench::small_scenes()));
  options::add_rsas(app, rsas, "RSA spec (repeatable; default grid:rule=woo,D=1, kdtree, bvh)");
  app.add_option("--rays", rays, "random queries per C_TS batch")
      ->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  app.add_option("--bench-threads", threads,
                 "also run every benchmark on N threads (per-thread costs, averaged)")
      ->check(CLI::Range(1, 64))
      ->type_name("N");
  bench::parse(app, argc, argv);
  if (scenes.empty()) scenes = bench::small_scenes();
  if (rsas.empty()) rsas = {"grid:rule=woo,D=1", "kdtree", "bvh"};

  std::vector<std::unique_ptr<primitive_case>> prims;
  std::vector<std::unique_ptr<step_case>> steps;
  const std::vector<std::string> kinds{"sphere",  "cylinder", "cone",
                                       "polygon", "triangle", "patch"};
  try {
    rng g{12345};
    for (const auto& kind : kinds) {
      const scene::scene s = primitive_scene(kind, g);
      auto p = std::make_shared<scene::prepared_scene>(s);
      for (bool succeed : {true, false}) {
        auto c = std::make_unique<primitive_case>(primitive_case{kind, succeed, p, {}});
        c->pairs = primitive_pairs(s, *p, succeed, g);
        auto* b = benchmark::RegisterBenchmark(
            ("test/" + kind + (succeed ? "/succ" : "/fail")).c_str(), bm_test, c.get());
        if (threads > 1) b->Threads(1)->Threads(static_cast<int>(threads));
        prims.push_back(std::move(c));
      }
    }
    for (const scene::spd::sized_name& spec : options::sized_scenes(scenes)) {
      auto s = std::make_shared<const scene::scene>(scene::spd::generate(spec));
      auto p = std::make_shared<const scene::prepared_scene>(*s);
      for (const auto& r : rsas) {
        auto c = std::make_unique<step_case>();
        c->rsa = r;
        c->scene_name = s->name;
        c->s = s;
        c->prepared = p;
        c->rays = static_cast<std::uint64_t>(rays);
        auto* b =
            benchmark::RegisterBenchmark(("step/" + r + "/" + s->name).c_str(), bm_step, c.get());
        if (threads > 1) b->Threads(1)->Threads(static_cast<int>(threads));
        steps.push_back(std::move(c));
      }
    }
  } catch (const rayprobe::error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }

  bench::keeping_reporter rep;
  benchmark::RunSpecifiedBenchmarks(&rep);
  benchmark::Shutdown();

  auto find = [&](const std::string& name, const char* key, double& v) {
    return rep.find(name, key, v);
  };
  std::printf("\n| primitive | C_succ [ns] | C_fail [ns] |\n|---|---|---|\n");
  for (const auto& k : kinds) {
    double s = 0, f = 0;
    const bool hs = find("test/" + k + "/succ", "C_succ[ns]", s),
               hf = find("test/" + k + "/fail", "C_fail[ns]", f);
    char a[32] = "-", b[32] = "-";
    if (hs) std::snprintf(a, sizeof a, "%.2f", s);
    if (hf) std::snprintf(b, sizeof b, "%.2f", f);
    std::printf("| %s | %s | %s |\n", k.c_str(), a, b);
  }
  std::printf(
      "\n| RSA | scene | C_TS [ns] | N̄TS | N̄IT | C_succ [ns] | C_fail [ns] | tests %% | ns/query "
      "|\n"
      "|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& c : steps) {
    const std::string n = "step/" + c->rsa + "/" + c->scene_name;
    double ts = 0, nts = 0, nit = 0, cs = 0, cf = 0, pct = 0, nq = 0;
    if (!find(n, "ns/query", nq)) continue;
    const bool has_ts = find(n, "C_TS[ns]", ts);
    find(n, "NTS", nts), find(n, "NIT", nit), find(n, "C_succ[ns]", cs), find(n, "C_fail[ns]", cf),
        find(n, "tests%", pct);
    char t[32] = "-";
    if (has_ts) std::snprintf(t, sizeof t, "%.2f", ts);
    std::printf("| %s | %s | %s | %.2f | %.2f | %.2f | %.2f | %.0f | %.1f |\n", c->rsa.c_str(),
                c->scene_name.c_str(), t, nts, nit, cs, cf, pct, nq);
  }
  return 0;
}
