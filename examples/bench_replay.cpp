// The ideal RSA's own costs, side by side in one run, on SPD scenes with the SPD testing
// procedure and an RSA of the registry:
//   recording overhead  TR of the RSA's uncounted shooter wrapped by the recorder, against TR of
//                       the same shooter unwrapped (target: at most 2% of TR), and per query;
//   replay loop         the recorded queries replayed through the ideal RSA's shooter (untimed,
//                       fingerprints not checked, as in the timed replays) against an oracle
//                       shooter that looks each answer up in a flat table and makes the same
//                       test, both asked through the shooter interface as the TP asks (a call
//                       the compiler can neither resolve nor inline), in units of the bare tests
//                       (the same tests on the same rays with nothing around them; target: at most
//                       5% of TMIN_RSA); the oracle's own excess over the bare tests is the shooter
//                       interface's (the call and the answer), which every RSA's run pays alike;
//   bytes per query     of the recording in memory and of its file.
// Each figure is the fastest of --passes runs in the thread's CPU time; the variants are timed in
// turns, --repeats times, and the table gives medians of the per-repeat ratios, with their min
// and max.
//
//   bench_replay [--rsa SPEC] [--res N] [--repeats K] [--passes P] [scene[:size] ...]
//
// Defaults: --rsa kdtree, --res 256, --repeats 7, --passes 3 (runs per figure), the ten SPD
// scenes at the paper's sizes. scripts/replay-instructions.sh counts the same costs in
// instructions under callgrind (one repeat, one pass), which a busy machine does not disturb.

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <rayprobe/method/recording_file.hpp>
#include <rayprobe/probe/clock.hpp>
#include <rayprobe/probe/recording.hpp>
#include <rayprobe/rsa/capture.hpp>
#include <rayprobe/rsa/ideal.hpp>
#include <rayprobe/rsa/registry.hpp>
#include <rayprobe/scene/fingerprint.hpp>
#include <rayprobe/scene/spd/spd.hpp>
#include <rayprobe/tp/spd_tracer.hpp>

#include "common/spd_options.hpp"

namespace {

using rayprobe::query_key;
using rayprobe::query_kind;
using rayprobe::rsa::shooter;
using rayprobe::scene::ray;

using query = rayprobe::rsa::captured_query;
using capture = rayprobe::rsa::capturing_shooter;

// The least a shooter that knows each query's answer can do: the id from a flat table by the
// query's key, one test for a hit — the interface's own cost, which every RSA's run pays too.
class oracle final : public shooter {
 public:
  oracle(std::shared_ptr<const rayprobe::scene::prepared_scene> p, const rayprobe::recording& rec)
      : p_(std::move(p)) {
    for (std::uint32_t u = 0; u < rec.units(); ++u) {
      first_.push_back(static_cast<std::uint32_t>(ids_.size()));
      for (const auto& r : rec.unit(u)) ids_.push_back(r.id);
    }
  }
  rayprobe::rsa::closest_hit closest(const ray& r, query_kind,
                                     const query_key& key) const override {
    const std::int32_t id = ids_[first_[key.unit] + key.index];
    if (id < 0) return {};
    rayprobe::rsa::closest_hit h;
    h.id = static_cast<std::uint32_t>(id);
    (void)p_->intersect(h.id, r, h.hit);
    return h;
  }
  std::uint32_t occluded(const ray& r, query_kind, const query_key& key) const override {
    const std::int32_t id = ids_[first_[key.unit] + key.index];
    if (id < 0) return rayprobe::rsa::no_object;
    (void)p_->occludes(static_cast<std::uint32_t>(id), r);
    return static_cast<std::uint32_t>(id);
  }
  std::string name() const override { return "oracle"; }

 private:
  std::shared_ptr<const rayprobe::scene::prepared_scene> p_;
  std::vector<std::int32_t> ids_;
  std::vector<std::uint32_t> first_;
};

std::uint64_t cpu_now() { return rayprobe::thread_cpu_clock::now(); }
double cpu_seconds_since(std::uint64_t t0) {
  return static_cast<double>(cpu_now() - t0) * rayprobe::thread_cpu_clock::seconds_per_tick();
}

struct stat {
  double median, lo, hi;
};
stat summary(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return {n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]), v.front(), v.back()};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app(
      "The ideal RSA's own costs on SPD scenes with the SPD testing procedure and an RSA of the\n"
      "registry: the recording overhead (TR of the RSA's uncounted shooter wrapped by the "
      "recorder\n"
      "against TR unwrapped; target at most 2% of TR), the replay loop (the recorded queries\n"
      "replayed through the ideal RSA's shooter against an oracle that looks each answer up in a\n"
      "flat table, in units of the bare tests; target at most 5% of TMIN_RSA) and the bytes per\n"
      "query of the recording in memory and of its file. Each figure is the fastest of --passes\n"
      "runs in the thread's CPU time; the variants are timed in turns, --repeats times, and the\n"
      "table gives medians of the per-repeat ratios, with their min and max.\n",
      "bench_replay");
  std::string rsa_spec = "kdtree";
  int res = 256, repeats = 7, passes = 3;
  std::vector<std::string> scene_specs;
  rayprobe::options::add_rsa(app, rsa_spec, "the RSA whose shooter is recorded and replayed");
  rayprobe::options::add_resolution(app, res, "pixels across the image", 8, 4096, "--res");
  rayprobe::options::add_repeats(app, repeats, "repeats of the variants, timed in turns");
  app.add_option("--passes", passes, "runs per figure (the fastest is kept)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  rayprobe::options::add_scene_arguments(
      app, scene_specs, "SPD scenes name[:size] (default: the ten at the paper's sizes)");
  app.footer(
      "scripts/replay-instructions.sh counts the same costs in instructions under callgrind (one\n"
      "repeat, one pass), which a busy machine does not disturb.");
  rayprobe::options::parse(app, argc, argv);
  const std::vector<rayprobe::scene::spd::sized_name> scenes =
      rayprobe::options::sized_scenes(scene_specs);

  try {
    std::printf(
        "Ideal RSA costs: %s, SPD procedure at %dx%d, one thread, CPU time, fastest of %d runs, "
        "medians of %d repeats in turns [min, max]\n",
        rsa_spec.c_str(), res, res, passes, repeats);
    std::printf("%-12s %9s %10s %24s %7s %24s %7s %24s %7s %8s\n", "scene", "queries", "TR [ms]",
                "recording overhead", "[ns/q]", "replayer overhead", "[ns/q]",
                "interface (any RSA)", "B/q mem", "B/q file");
    std::vector<double> all_rec, all_loop, all_iface;
    for (const rayprobe::scene::spd::sized_name& n : scenes) {
      const std::string name = n.scene->name;
      const rayprobe::scene::scene s = rayprobe::scene::spd::generate(n);
      const auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
      const rayprobe::rsa::built_rsa b = rayprobe::rsa::build(rsa_spec, p, &s);
      rayprobe::tp::spd_settings st;
      st.resolution = res;
      st.make_image = false;
      const std::uint32_t units = rayprobe::tp::spd_units(s, st);
      const rayprobe::recording_info info{s.name, rayprobe::scene::scene_fingerprint(s),
                                          rayprobe::tp::spd_settings_string(st, res), 0};

      // The recording and the queries it answers.
      rayprobe::recording rec(info, units);
      std::vector<query> qs;
      {
        auto recorder = std::make_shared<rayprobe::rsa::recording_shooter>(b.timed, rec);
        const capture cap(*recorder, qs);
        (void)rayprobe::tp::trace_spd(s, cap, st);
      }
      const std::vector<std::int32_t> ids = rayprobe::rsa::recorded_ids(rec, qs);  // in query order

      // Each figure of a repeat is the fastest of `passes` runs in this thread's CPU time (a
      // preemption of the shared machine is nobody's cost); the loops' order turns with the repeat.
      auto fastest = [&](auto&& run) {
        double best = 0;
        for (int i = 0; i < passes; ++i) {
          const double t = run();
          if (i == 0 || t < best) best = t;
        }
        return best;
      };
      std::uint64_t sink = 0;
      auto run_plain = [&] { return rayprobe::tp::trace_spd(s, *b.timed, st).cpu_seconds; };
      auto run_recorded = [&] {
        rayprobe::recording r2(info, units);
        const auto recorder = std::make_shared<rayprobe::rsa::recording_shooter>(b.timed, r2);
        return rayprobe::tp::trace_spd(s, *recorder, st).cpu_seconds;
      };
      auto run_bare = [&] {
        const std::uint64_t t0 = cpu_now();
        for (std::size_t i = 0; i < qs.size(); ++i) {
          if (ids[i] < 0) continue;
          const auto id = static_cast<std::uint32_t>(ids[i]);
          if (qs[i].any) {
            sink += p->occludes(id, qs[i].r);
          } else {
            rayprobe::scene::hit h;
            sink += p->intersect(id, qs[i].r, h);
          }
        }
        return cpu_seconds_since(t0);
      };
      // The oracle and the ideal RSA are asked through the shooter interface, as the TP asks
      // (a call the compiler cannot resolve or inline).
      auto ask_all = [&](const shooter& asked) {
        const shooter* volatile opaque = &asked;
        const shooter& via = *opaque;
        const std::uint64_t t0 = cpu_now();
        for (const query& q : qs) {
          if (q.any)
            sink += via.occluded(q.r, q.kind, q.key);
          else
            sink += via.closest(q.r, q.kind, q.key).id;
        }
        return cpu_seconds_since(t0);
      };
      const oracle o(p, rec);
      auto run_oracle = [&] { return ask_all(o); };
      auto run_replay = [&] {
        rayprobe::replayer rp(rec);
        const rayprobe::rsa::replay_shooter ideal(p, rp, {}, false, units, false);
        const double t = ask_all(ideal);
        rp.finish();
        return t;
      };

      std::vector<double> rec_ratio, rec_ns, loop_ratio, iface_ratio, per_query_ns, tr;
      for (int k = 0; k < repeats; ++k) {
        // TR with and without the recorder (alternating which goes first).
        double plain = 0, recorded = 0;
        if (k % 2 == 0) {
          plain = fastest(run_plain);
          recorded = fastest(run_recorded);
        } else {
          recorded = fastest(run_recorded);
          plain = fastest(run_plain);
        }
        tr.push_back(plain);
        rec_ratio.push_back(recorded / plain - 1);
        rec_ns.push_back((recorded - plain) / static_cast<double>(qs.size()) * 1e9);

        // The replay loop against the bare single tests, and the oracle between them, in turns.
        const std::function<double()> variants[3] = {run_bare, run_oracle, run_replay};
        double t[3];
        for (int j = 0; j < 3; ++j) {
          const int which = (j + k) % 3;
          t[which] = fastest(variants[which]);
        }
        const double bare = t[0], known = t[1], loop = t[2];
        loop_ratio.push_back((loop - known) / bare);
        iface_ratio.push_back((known - bare) / bare);
        per_query_ns.push_back((loop - known) / static_cast<double>(qs.size()) * 1e9);
      }
      if (sink == 42) std::printf(" ");  // keeps the loops

      const std::string path =
          (std::filesystem::temp_directory_path() / ("bench_replay_" + name + ".rprec")).string();
      rayprobe::write_recording(rec, path);
      const double file_bytes = static_cast<double>(std::filesystem::file_size(path)) /
                                static_cast<double>(rec.queries());
      std::filesystem::remove(path);

      const stat r = summary(rec_ratio), l = summary(loop_ratio), t = summary(tr),
                 f = summary(iface_ratio), ns = summary(per_query_ns), rn = summary(rec_ns);
      all_rec.push_back(r.median);
      all_loop.push_back(l.median);
      all_iface.push_back(f.median);
      char rc[64], lc[64], fc[64];
      std::snprintf(rc, sizeof rc, "%+.2f%% [%+.1f, %+.1f]", r.median * 100, r.lo * 100,
                    r.hi * 100);
      std::snprintf(lc, sizeof lc, "%+.2f%% [%+.1f, %+.1f]", l.median * 100, l.lo * 100,
                    l.hi * 100);
      std::snprintf(fc, sizeof fc, "%+.1f%% [%+.1f, %+.1f]", f.median * 100, f.lo * 100,
                    f.hi * 100);
      std::printf("%-12s %9llu %10.2f %24s %7.2f %24s %7.2f %24s %7.2f %8.2f\n", s.name.c_str(),
                  static_cast<unsigned long long>(rec.queries()), t.median * 1e3, rc, rn.median, lc,
                  ns.median, fc, static_cast<double>(sizeof(rayprobe::record)), file_bytes);
      std::fflush(stdout);
    }
    const stat r = summary(all_rec), l = summary(all_loop), f = summary(all_iface);
    std::printf(
        "median over scenes: recording overhead %+.2f%% of TR (target <= 2%%); replayer overhead "
        "%+.2f%% of the bare tests\n"
        "(target <= 5%%), above the %+.1f%% that the shooter interface itself costs (the call and "
        "the answer, paid by\n"
        "every RSA's run alike, so part of TAPP)\n",
        r.median * 100, l.median * 100, f.median * 100);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_replay: %s\n", e.what());
    return 1;
  }
  return 0;
}
