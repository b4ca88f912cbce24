// Where the ideal RSA's recordings of several RSAs differ, on SPD scenes under the SPD testing
// procedure: closest-hit answers (every correct RSA finds the same closest object, ties at equal
// distance aside) and any-hit answers (any occluder is correct, so each RSA records its own), and
// what the replayed tests cost in vertices per test (a polygon's test costs with its vertices; a
// sphere or cone counts 1). Where the replayed occluders differ in cost, TMIN_RSA — and so YAPP —
// differs between RSAs although TAPP does not. With --occluder nearest, each occluded query records
// the nearest object on its ray instead (as the experiments do): then the any-hit answers agree
// too.
//
//   replay_answers [--rsa SPEC]... [--res N] [--occluder found|nearest] [scene[:size] ...]
//
// Defaults: grid:rule=woo,D=1, kdtree and bvh; --res 256; --occluder found; the ten SPD scenes at
// the paper's sizes.

#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include <rayprobe/probe/recording.hpp>
#include <rayprobe/rsa/capture.hpp>
#include <rayprobe/rsa/ideal.hpp>
#include <rayprobe/rsa/registry.hpp>
#include <rayprobe/scene/spd/spd.hpp>
#include <rayprobe/tp/spd_tracer.hpp>

#include "bench_common.hpp"

namespace {

// The recorded id of every query, in the order the procedure asked them, and whether it was
// any-hit.
struct answers {
  std::vector<std::int32_t> id;
  std::vector<bool> any;
};

answers record(const rayprobe::scene::scene& s,
               std::shared_ptr<const rayprobe::scene::prepared_scene> p, const std::string& spec,
               const rayprobe::tp::spd_settings& st, bool nearest) {
  const auto b = rayprobe::rsa::build(spec, p, &s);
  rayprobe::recording rec({s.name, 0, "replay_answers", 0}, rayprobe::tp::spd_units(s, st));
  auto recorder =
      std::make_shared<rayprobe::rsa::recording_shooter>(b.timed, rec, nearest ? b.timed : nullptr);
  std::vector<rayprobe::rsa::captured_query> qs;
  const rayprobe::rsa::capturing_shooter cap(*recorder, qs);
  (void)rayprobe::tp::trace_spd(s, cap, st);
  answers a;
  a.id = rayprobe::rsa::recorded_ids(rec, qs);
  for (const auto& q : qs) a.any.push_back(q.any);
  return a;
}

double vertices(const rayprobe::scene::shape& g) {
  if (const auto* pg = std::get_if<rayprobe::scene::polygon>(&g))
    return static_cast<double>(pg->vertices.size());
  if (const auto* pp = std::get_if<rayprobe::scene::patch>(&g))
    return static_cast<double>(pp->vertices.size());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app(
      "Where the ideal RSA's recordings of several RSAs differ, on SPD scenes under the SPD "
      "testing\n"
      "procedure: closest-hit answers (every correct RSA finds the same closest object, ties at\n"
      "equal distance aside) and any-hit answers (any occluder is correct, so each RSA records "
      "its\n"
      "own), and what the replayed tests cost in vertices per test (a polygon's test costs with "
      "its\n"
      "vertices; a sphere or cone counts 1). Where the replayed occluders differ in cost, "
      "TMIN_RSA\n"
      "-- and so YAPP -- differs between RSAs although TAPP does not.\n",
      "replay_answers");
  std::vector<std::string> specs, scene_specs;
  int res = 256;
  std::string occluder = "found";
  rayprobe::options::add_rsas(app, specs,
                              "an RSA spec, the first the reference (repeatable, two or more;\n"
                              "default grid:rule=woo,D=1, kdtree and bvh)");
  rayprobe::options::add_resolution(app, res, "pixels across the image", 8, 4096, "--res");
  app.add_option("--occluder", occluder,
                 "what an occluded query records: the occluder the RSA found, or the nearest\n"
                 "object on its ray (as the experiments do; then the any-hit answers agree too)")
      ->check(CLI::IsMember({"found", "nearest"}))
      ->capture_default_str();
  rayprobe::options::add_scene_arguments(
      app, scene_specs, "SPD scenes name[:size] (default: the ten at the paper's sizes)");
  rayprobe::options::parse(app, argc, argv);
  if (specs.empty()) specs = {"grid:rule=woo,D=1", "kdtree", "bvh"};
  if (specs.size() < 2) rayprobe::options::usage_error(app, "--rsa: give two or more RSAs");
  try {
    std::printf(
        "Recorded answers against %s's, SPD procedure at %dx%d, occluder %s; vertices per replayed "
        "test (closest / any-hit)\n",
        specs[0].c_str(), res, res, occluder.c_str());
    for (const rayprobe::scene::spd::sized_name& n : rayprobe::options::sized_scenes(scene_specs)) {
      const rayprobe::scene::scene s = rayprobe::scene::spd::generate(n);
      const auto p = std::make_shared<const rayprobe::scene::prepared_scene>(s);
      rayprobe::tp::spd_settings st;
      st.resolution = res;
      st.make_image = false;
      std::vector<answers> all;
      for (const std::string& spec : specs)
        all.push_back(record(s, p, spec, st, occluder == "nearest"));
      for (std::size_t k = 0; k < specs.size(); ++k) {
        const answers& a = all[k];
        const answers& ref = all[0];
        if (a.id.size() != ref.id.size())
          throw std::runtime_error("the RSAs issued different numbers of queries");
        std::uint64_t hits[2] = {0, 0}, differ[2] = {0, 0};
        double verts[2] = {0, 0};
        for (std::size_t i = 0; i < a.id.size(); ++i) {
          const int any = a.any[i] ? 1 : 0;
          differ[any] += a.id[i] != ref.id[i];
          if (a.id[i] >= 0) {
            ++hits[any];
            verts[any] += vertices(s.objects[static_cast<std::size_t>(a.id[i])].geometry);
          }
        }
        std::printf(
            "%-12s %-52s closest: %8llu hits, %7llu differ; any-hit: %8llu occluded, %7llu differ; "
            "vertices %.2f / %.2f\n",
            s.name.c_str(), specs[k].c_str(), static_cast<unsigned long long>(hits[0]),
            static_cast<unsigned long long>(differ[0]), static_cast<unsigned long long>(hits[1]),
            static_cast<unsigned long long>(differ[1]), hits[0] ? verts[0] / hits[0] : 0.0,
            hits[1] ? verts[1] / hits[1] : 0.0);
      }
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "replay_answers: %s\n", e.what());
    return 1;
  }
  return 0;
}
