// The cost of the probe's run-time switch: the reference kd-tree's and BVH's traversals over an
// SPD scene's queries, instantiated three ways in this one program —
//   compiled out    rayprobe::no_counts: no hook at all (what RAYPROBE_ENABLE=0 gives);
//   switch off      rayprobe::switched_counts with set_hooks_active(false): a probe's timed run;
//   switch on       rayprobe::switched_counts with the switch on: a counted run, for scale —
// each over the queries of one run of the SPD testing procedure (captured first, then asked in a
// tight loop), timed in this thread's CPU time. The three take turns, `--rounds` times, in
// rotating order; each figure is the median of its rounds, and each ratio the median of the
// rounds' ratios to the compiled-out loop of the same round.
//
//   bench_probe_cost [--scenes LIST] [--rounds N] [--resolution N]

#include <rayprobe/probe/clock.hpp>
#include <rayprobe/probe/counters.hpp>
#include <rayprobe/rsa/bvh.hpp>
#include <rayprobe/rsa/capture.hpp>
#include <rayprobe/rsa/kdtree.hpp>
#include <rayprobe/rsa/registry.hpp>
#include <rayprobe/scene/prepared.hpp>
#include <rayprobe/scene/spd/spd.hpp>
#include <rayprobe/tp/spd_tracer.hpp>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "bench_common.hpp"

namespace {

using namespace rayprobe;

template <class RSA, class Counts>
std::uint64_t ask_all(const RSA& rsa, const std::vector<rsa::captured_query>& qs) {
  std::uint64_t sink = 0;
  for (const rsa::captured_query& q : qs) {
    Counts c;
    if (q.any) {
      const std::uint32_t id = rsa.occluded(q.r, c);
      rayprobe::commit(q.kind, id != rsa::no_object, c);
      sink += id;
    } else {
      const rsa::closest_hit h = rsa.closest(q.r, c);
      rayprobe::commit(q.kind, h.found(), c);
      sink += h.id;
    }
  }
  return sink;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct result {
  double out = 0, off = 0, on = 0;  // median seconds
  double r_off = 0, r_on = 0;       // median ratios to the compiled-out loop
};

template <class RSA>
result measure(const RSA& rsa, const std::vector<rsa::captured_query>& qs, int rounds) {
  std::vector<double> out, off, on, r_off, r_on;
  std::uint64_t sink = 0;
  auto time = [&](int which) {
    rayprobe::set_hooks_active(which == 2);
    const std::uint64_t t0 = thread_cpu_clock::now();
    if (which == 0)
      sink += ask_all<RSA, no_counts>(rsa, qs);
    else
      sink += ask_all<RSA, switched_counts>(rsa, qs);
    const double s =
        static_cast<double>(thread_cpu_clock::now() - t0) * thread_cpu_clock::seconds_per_tick();
    rayprobe::set_hooks_active(true);
    return s;
  };
  for (int i = 0; i < 2; ++i) (void)time(i);  // warm-up
  for (int r = 0; r < rounds; ++r) {
    double t[3];
    for (int k = 0; k < 3; ++k) {
      const int which = (r + k) % 3;  // rotating order
      t[which] = time(which);
    }
    out.push_back(t[0]);
    off.push_back(t[1]);
    on.push_back(t[2]);
    r_off.push_back(t[1] / t[0]);
    r_on.push_back(t[2] / t[0]);
  }
  if (sink == 42) std::printf(" ");
  return {median(out), median(off), median(on), median(r_off), median(r_on)};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app(
      "The cost of the probe's run-time switch: the reference kd-tree's and BVH's traversals over\n"
      "an SPD scene's queries, compiled out (rayprobe::no_counts, what RAYPROBE_ENABLE=0 gives),\n"
      "switch off (a probe's timed run) and switch on (a counted run, for scale), each over the\n"
      "queries of one run of the SPD testing procedure, timed in this thread's CPU time. The "
      "three\n"
      "take turns, --rounds times, in rotating order; each figure is the median of its rounds, "
      "and\n"
      "each ratio the median of the rounds' ratios to the compiled-out loop of the same round.\n",
      "bench_probe_cost");
  std::vector<std::string> scene_specs = {"balls:4", "gears:4", "lattice:12", "teapot:12",
                                          "tetra:6"};
  int rounds = 7, resolution = 0;
  rayprobe::options::add_scenes(app, scene_specs, "SPD scenes name[:size], comma-separated")
      ->capture_default_str();
  app.add_option("--rounds", rounds, "turns of the three variants")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  rayprobe::options::add_resolution(
      app, resolution, "pixels across the image (0: the scene's view, 512 for the SPD)", 0, 4096);
  rayprobe::options::parse(app, argc, argv);
  try {
    std::printf(
        "| scene | RSA | queries | compiled out [ms] | switch off [ms] | off / out | switch on "
        "[ms] | on / out |\n");
    std::printf("|---|---|---:|---:|---:|---:|---:|---:|\n");
    std::vector<double> all_off;
    for (const scene::spd::sized_name& sc : options::sized_scenes(scene_specs)) {
      const scene::scene s = scene::spd::generate(sc);
      auto prepared = std::make_shared<const scene::prepared_scene>(s);
      for (const char* rsa_name : {"kdtree", "bvh"}) {
        const rsa::built_rsa built = rsa::build(rsa_name, prepared, &s);
        std::vector<rsa::captured_query> qs;
        rsa::capturing_shooter cap(*built.timed, qs);
        tp::spd_settings st;
        st.resolution = resolution;
        st.make_image = false;
        (void)tp::trace_spd(s, cap, st);
        result r;
        if (std::string(rsa_name) == "kdtree")
          r = measure(
              dynamic_cast<const rsa::rsa_shooter<rsa::kdtree, no_counts>&>(*built.timed).rsa(), qs,
              rounds);
        else
          r = measure(
              dynamic_cast<const rsa::rsa_shooter<rsa::bvh, no_counts>&>(*built.timed).rsa(), qs,
              rounds);
        all_off.push_back(r.r_off);
        std::printf("| %s | %s | %zu | %.2f | %.2f | %.4f | %.2f | %.4f |\n", sc.text().c_str(),
                    rsa_name, qs.size(), r.out * 1e3, r.off * 1e3, r.r_off, r.on * 1e3, r.r_on);
        std::fflush(stdout);
      }
    }
    std::printf(
        "\nswitch off / compiled out, median over the rows: %.4f (%d rounds each, thread CPU "
        "time)\n",
        median(all_off), rounds);
  } catch (const rayprobe::error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
