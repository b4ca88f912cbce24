#pragma once
/// \file tp/scene_experiments.hpp
/// The experiments of several RSAs on one scene, with the checks that need all of them: every
/// replay on the scene's one ideal RSA (shared_ideal.hpp), the RSAs' repeats taking turns on
/// threads of their own (turns.hpp) or each experiment whole after the other, the invariants every
/// exact RSA must share, whether their recordings agree, the replays of identical recordings pooled
/// into one TMIN_RSA and TAPP (method/ideal_pool.hpp), and YAPP's agreement between the RSAs.

#include <chrono>
#include <cstddef>
#include <exception>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "../method/consistency.hpp"
#include "../rsa/registry.hpp"
#include "../scene/prepared.hpp"
#include "counts.hpp"
#include "detail/scene_checks.hpp"
#include "experiment.hpp"
#include "settings.hpp"
#include "shared_ideal.hpp"
#include "turns.hpp"

namespace rayprobe::tp {

/// How the RSAs' experiments on one scene run.
struct scene_settings {
  /// Every experiment's settings (its ideal RSA, recording file and progress are set here).
  experiment_settings experiment;
  run_order order = run_order::turns;
  ideal_mode ideal = ideal_mode::pooled;
  /// YAPPs of one scene further apart than this (relative) are flagged.
  double yapp_tolerance = 0.05;
  /// The recording file of an RSA's experiment, from its spec (null or empty: in memory).
  std::function<std::string(const std::string& spec)> recording_file;
  /// Told before each phase of experiment j (the index of its spec), once it holds its turn.
  std::function<void(std::size_t j, const char* phase, int i, int n)> progress;
};

/// One RSA's experiment on the scene.
struct scene_rsa {
  std::string spec;            ///< as given
  experiment_result result;    ///< its row carries the scene's notes and flags
  bool exact_tests = true;     ///< the RSA's tests are the scene's exact ones
  double seconds = 0;          ///< the wall time its experiment ran (held its turns)
  std::string recording_file;  ///< where its recording went (empty: in memory)
};

/// The experiments of the RSAs on one scene.
struct scene_result {
  std::string scene;
  std::vector<scene_rsa> rsas;  ///< in the order of the specs
  /// The scene's invariants (the exact RSAs'; without one, the first RSA's).
  std::optional<ray_counts> invariants;
  /// Whether the RSAs' recordings are identical (unknown: a single RSA).
  replays_known recordings = replays_known::unknown;
  /// What a program may show: "<rsa>: <what>" for RSAs whose invariants differ (float tests).
  std::vector<std::string> notes;
};

/// Builds the RSA of a spec for the scene (e.g. a reference RSA of the registry, or an adapter's).
using rsa_builder = std::function<rsa_under_test(const std::string& spec)>;

namespace detail {

/// Runs experiment j of `specs` into `out`, on this thread, taking its turns in `order` (null:
/// no turns); an exception is kept in *error.
inline void run_scene_experiment(const scene::scene& s,
                                 const std::shared_ptr<const scene::prepared_scene>& prepared,
                                 const std::string& spec, std::size_t j, const rsa_builder& build,
                                 const scene_settings& st,
                                 const std::shared_ptr<shared_ideal>& ideal, turns* order,
                                 scene_rsa& out, std::exception_ptr& error) {
  experiment_settings sj = st.experiment;
  sj.ideal = ideal;
  sj.progress = [&, j](const char* phase, int i, int n) {
    const std::string ph = phase;
    if (order) order->take(j, ph == "build" || ph == "counted" || ph == "warm-up" ? 0 : i + 1);
    if (st.progress) st.progress(j, phase, i, n);
  };
  out.spec = spec;
  out.recording_file = sj.recording_file =
      st.recording_file ? st.recording_file(spec) : std::string();
  const auto t0 = std::chrono::steady_clock::now();
  try {
    out.result = run_spd_experiment(
        s, prepared,
        [&] {
          rsa_under_test u = build(spec);
          out.exact_tests = u.exact_tests;
          return u;
        },
        sj);
  } catch (...) {
    error = std::current_exception();
  }
  if (order) {
    order->finish(j);
    out.seconds = order->seconds(j);
  } else {
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
}

}  // namespace detail

/// Runs the experiment of every RSA of `specs` on the scene and checks them together (see the
/// file comment). Throws the first experiment's error, and divergence_error when two exact RSAs
/// give different invariants.
inline scene_result run_scene_experiments(const scene::scene& s,
                                          std::shared_ptr<const scene::prepared_scene> prepared,
                                          const std::vector<std::string>& specs,
                                          const rsa_builder& build, const scene_settings& st = {}) {
  const std::size_t n = specs.size();
  const bool in_turns = st.order == run_order::turns;
  // Every replay of the scene in one place: on a thread of the ideal RSA's own when the RSAs'
  // experiments take turns on threads of their own, else on this thread, where they all run.
  const auto ideal = std::make_shared<shared_ideal>(prepared, in_turns && n > 1);
  scene_result out;
  out.scene = s.name;
  out.rsas.resize(n);
  std::vector<std::exception_ptr> errors(n);
  turns order(n);
  auto run_one = [&](std::size_t j) {
    detail::run_scene_experiment(s, prepared, specs[j], j, build, st, ideal,
                                 in_turns ? &order : nullptr, out.rsas[j], errors[j]);
  };
  if (in_turns && n > 1) {
    std::vector<std::thread> threads;
    for (std::size_t j = 0; j < n; ++j) threads.emplace_back(run_one, j);
    for (auto& t : threads) t.join();
  } else {
    for (std::size_t j = 0; j < n; ++j) run_one(j);
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  std::vector<detail::scene_entry> es;
  for (scene_rsa& r : out.rsas) es.push_back({&r.result, r.exact_tests});
  if (st.ideal == ideal_mode::pooled) detail::pool_identical_replays(es);
  out.invariants = detail::check_invariants(s.name, es, out.notes);
  out.recordings = detail::compare_recordings(es);
  detail::flag_yapp(es, out.recordings, st.yapp_tolerance);
  return out;
}

/// The same for RSA specs of the registry (e.g. "kdtree", "grid:rule=woo,D=1").
inline scene_result run_scene_experiments(const scene::scene& s,
                                          std::shared_ptr<const scene::prepared_scene> prepared,
                                          const std::vector<std::string>& specs,
                                          const scene_settings& st = {}) {
  return run_scene_experiments(
      s, prepared, specs, [&](const std::string& spec) { return registry_rsa(s, prepared, spec); },
      st);
}

}  // namespace rayprobe::tp
