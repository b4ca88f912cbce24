// Throughput of the Embree adapter's three modes (the builder also at quality medium, without
// spatial splits) beside the reference BVH on SPD scenes: the
// queries of one SPD testing-procedure run (captured once, through the BVH) are replayed in a
// tight loop through each RSA's uncounted shooter on one thread; best of --repeat runs. Also
// prints each RSA's build time, the TP's wall time TR with it, whether the TP's invariants
// (queries and hits by kind) agree with the BVH's (else the difference in all queries and in all
// hits, e.g. "+3q-1h"), and how many answers to the captured queries differ from the BVH's
// (closest: the object id; shadow: occluded or not).
//
//   rayprobe_embree_bench [--res N] [--repeat K] [--device CONFIG] [scene[:size] ...]
//
// Defaults: --res 128, --repeat 3, --device threads=1, the ten SPD scenes at the paper's sizes.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <rayprobe/embree/embree.hpp>
#include <rayprobe/rsa/capture.hpp>
#include <rayprobe/rsa/registry.hpp>
#include <rayprobe/scene/spd/spd.hpp>
#include <rayprobe/tp/spd_tracer.hpp>

#include "common/spd_options.hpp"

namespace {

using rayprobe::query_kind;
using rayprobe::rsa::shooter;
using rayprobe::scene::ray;

using query = rayprobe::rsa::captured_query;
using capture = rayprobe::rsa::capturing_shooter;

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Seconds for one pass over the queries; the answers folded into a sink so nothing is skipped.
double pass(const shooter& s, const std::vector<query>& qs, std::uint64_t& sink) {
  const double t0 = now();
  for (const query& q : qs) {
    if (q.any)
      sink += s.occluded(q.r, q.kind, {});
    else
      sink += s.closest(q.r, q.kind, {}).id;
  }
  return now() - t0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app(
      "Throughput of the Embree adapter's three modes (the builder also at quality medium, "
      "without\n"
      "spatial splits) beside the reference BVH on SPD scenes: the queries of one SPD\n"
      "testing-procedure run (captured once, through the BVH) are replayed in a tight loop "
      "through\n"
      "each RSA's uncounted shooter on one thread; best of --repeat runs. Also prints each RSA's\n"
      "build time, the TP's wall time TR with it, whether the TP's invariants (queries and hits "
      "by\n"
      "kind) agree with the BVH's (else the difference in all queries and in all hits, e.g.\n"
      "\"+3q-1h\"), and how many answers to the captured queries differ from the BVH's (closest:\n"
      "the object id; shadow: occluded or not).\n",
      "rayprobe_embree_bench");
  int res = 128, repeat = 3;
  std::string device = "threads=1";
  std::vector<std::string> scene_specs;
  rayprobe::options::add_resolution(app, res, "pixels across the image", 1, 16384, "--res");
  rayprobe::options::add_repeats(app, repeat, "passes over the captured queries (the best is kept)",
                                 1, 1000, "--repeat");
  app.add_option("--device", device, "the Embree device's configuration")
      ->type_name("CONFIG")
      ->capture_default_str();
  rayprobe::options::add_scene_arguments(
      app, scene_specs, "SPD scenes name[:size] (default: the ten at the paper's sizes)");
  rayprobe::options::parse(app, argc, argv);
  const std::vector<rayprobe::scene::spd::sized_name> scenes =
      rayprobe::options::sized_scenes(scene_specs);

  try {
    std::printf(
        "SPD TP at %dx%d, one thread; Embree device \"%s\"; best of %d passes over the captured "
        "queries\n",
        res, res, device.c_str(), repeat);
    std::printf("%-12s %6s %8s  %-42s %8s %9s %8s %14s %7s\n", "scene", "N", "queries", "rsa",
                "TB[s]", "Mq/s", "TR[s]", "invariants", "differ");
    for (const rayprobe::scene::spd::sized_name& named : scenes) {
      const auto s = rayprobe::scene::spd::generate(named);
      auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
      rayprobe::tp::spd_settings st;
      st.resolution = res;
      st.threads = 1;
      st.make_image = false;

      struct row {
        std::string name;
        double tb;
        std::shared_ptr<const shooter> timed;
        std::optional<rayprobe::census> census;
      };
      std::vector<row> rows;
      {
        const auto b = rayprobe::rsa::build("bvh", p);
        rows.push_back({b.name, b.build_seconds, b.timed, b.census});
      }
      for (const char* m : {"embree", "embree-user", "embree-bvh", "embree-bvh:quality=medium"}) {
        const auto b = rayprobe::embree::build(m, s, p, device);
        rows.push_back({b.rsa.name, b.rsa.build_seconds, b.rsa.timed, b.census});
      }

      std::vector<query> qs;
      const capture cap(*rows[0].timed, qs);
      const auto ref = rayprobe::tp::trace_spd(s, cap, st);
      std::vector<std::uint32_t> want;
      for (const query& q : qs)
        want.push_back(q.any
                           ? (rows[0].timed->occluded(q.r, q.kind, {}) != rayprobe::rsa::no_object)
                           : rows[0].timed->closest(q.r, q.kind, {}).id);

      for (const row& r : rows) {
        std::uint64_t sink = 0;
        double best = 1e300;
        for (int k = 0; k < repeat; ++k) best = std::min(best, pass(*r.timed, qs, sink));
        std::size_t differ = 0;
        for (std::size_t i = 0; i < qs.size(); ++i) {
          const query& q = qs[i];
          const std::uint32_t got =
              q.any ? (r.timed->occluded(q.r, q.kind, {}) != rayprobe::rsa::no_object)
                    : r.timed->closest(q.r, q.kind, {}).id;
          differ += got != want[i];
        }
        const auto tp = rayprobe::tp::trace_spd(s, *r.timed, st);
        const bool same =
            tp.counts.issued == ref.counts.issued && tp.counts.hits == ref.counts.hits;
        auto total = [](const auto& a) {
          long long n = 0;
          for (auto v : a) n += static_cast<long long>(v);
          return n;
        };
        char inv[64];
        std::snprintf(inv, sizeof inv, "%+lldq%+lldh",
                      total(tp.counts.issued) - total(ref.counts.issued),
                      total(tp.counts.hits) - total(ref.counts.hits));
        std::printf("%-12s %6zu %8zu  %-42s %8.4f %9.3f %8.3f %14s %7zu%s\n", named.text().c_str(),
                    p->size(), qs.size(), r.name.c_str(), r.tb, double(qs.size()) / best * 1e-6,
                    tp.seconds, same ? "same" : inv, differ, sink == 42 ? " " : "");
      }
      for (const row& r : rows)
        if (r.census)
          std::printf("%-12s   census of %s: NG %llu, NE %llu, NEE %llu, NER %llu (NER/N %.3f)\n",
                      "", r.name.c_str(), static_cast<unsigned long long>(r.census->NG),
                      static_cast<unsigned long long>(r.census->NE),
                      static_cast<unsigned long long>(r.census->NEE),
                      static_cast<unsigned long long>(r.census->NER),
                      double(r.census->NER) / double(p->size()));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
