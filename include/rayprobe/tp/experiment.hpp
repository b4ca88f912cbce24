#pragma once
/// \file tp/experiment.hpp
/// One experiment of the method on the SPD testing procedure: a scene and an RSA spec through the
/// core protocol — build (TB), counted run that records the ideal RSA, interleaved timed runs (TR)
/// and replay runs (TR_MIN, and TMIN_RSA by the chosen estimator) — giving one row of the minimum
/// test output. Replays must reproduce the counted run's invariants and image exactly; the first
/// replay also checks every query's fingerprint, untimed, so the timed replays carry no hashing.
///
/// T_IT by one of two estimators (experiment_settings::t_it_estimator):
///   per-call   — the RSA's own tests timed inside a run of its own by per-call cycle-counter
///                timers (test_timing_counts.hpp), the reads' cost measured in context and
///                subtracted, scaled by the counted run's tests over the tests timed; the RSA's
///                own mix of tests. Needs the RSA's tests to reach its Counts (the reference
///                RSAs, embree-bvh).
///   cost-model — N_succ·C_succ + N_fail·C_fail: C_succ is TMIN_RSA per replayed test (every
///                replayed closest-hit test succeeds); C_fail is the time of a failing test,
///                re-timed in a batch on the recorded rays against other objects of the scene
///                (the scene's mix of object kinds, not the RSA's own mix of failing tests).
/// per-call falls back to cost-model, saying so in a note, for an RSA whose tests it cannot time.
///
/// A shadow query is recorded with the nearest object on its ray, not the occluder the RSA met
/// first (experiment_settings::nearest_occluder; rsa::recording_shooter), so the replayed tests,
/// and with them TMIN_RSA and YAPP, are the same for every RSA on a scene.

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "../probe/clock.hpp"
#include "../method/protocol.hpp"
#include "../probe/recording.hpp"
#include "../method/recording_file.hpp"
#include "../probe/retime.hpp"
#include "../rsa/ideal.hpp"
#include "../rsa/registry.hpp"
#include "../scene/fingerprint.hpp"
#include "../scene/prepared.hpp"
#include "../probe/timer.hpp"
#include "shared_ideal.hpp"
#include "spd_tracer.hpp"

namespace rayprobe::tp {

/// Settings of an SPD experiment.
struct experiment_settings {
  spd_settings tp;                   ///< the testing procedure (threads apply to every run)
  int repeats = 5;                   ///< timed and replay runs
  int warmup = 1;                    ///< discarded timed runs and replays before them
  /// TMIN_RSA: batch (default: see docs/estimators.md), per-call, sampled:K or difference.
  std::string estimator = "batch";
  /// T_IT: per-call (default: docs/estimators.md) or cost-model (see the file comment).
  std::string t_it_estimator = "per-call";
  double max_cv = 0.05;              ///< flag time figures whose spread exceeds this
  /// The value that summarises each time figure's repeats (the median, or the fastest repeat).
  repeat_summary summary = repeat_summary::median;
  /// The row's time base. "thread-cpu" (default): every time — TR, TR_MIN, TMIN_RSA, T_IT, TB —
  /// is work, CPU time summed over the threads that did it, so the ratios do not change with the
  /// thread count and a preemption on a shared machine costs a run nothing. "wall": the steady
  /// clock around TR, TR_MIN and TB, for runs of one thread only (on several threads a run's wall
  /// time and its tests' summed time are two bases). Either way the timed runs' wall time is
  /// kept as TR_wall, the parallel speed.
  std::string clock = "thread-cpu";
  /// When set, the recording goes to this file after the counted run (not kept in memory) and
  /// every replay streams it unit by unit; the seconds spent reading blocks (on the row's time
  /// base) are subtracted from TR_MIN.
  std::string recording_file;
  /// Any-hit replays test the nearest object on the shadow ray (true: the same occluder for every
  /// RSA, so TMIN_RSA and YAPP do not depend on it) or the occluder the RSA met first (false).
  bool nearest_occluder = true;
  /// Told before each phase ("build", "counted", "timed", "replay") with the repeat and repeats.
  std::function<void(const char*, int, int)> progress;
  /// The scene's ideal RSA, shared by the experiments of several RSAs on one scene (made over
  /// the same prepared objects): their replays then run in one place and replay one recording
  /// where theirs are identical. Null: the experiment makes one of its own, replaying on its
  /// own thread.
  std::shared_ptr<shared_ideal> ideal;
};

/// What an experiment gives: the row, the counted run's invariants and image.
struct experiment_result {
  minimum_test_output row;
  spd_result counted;          ///< invariants, image and settings of the counted run
  std::uint64_t replays = 0;   ///< replay runs checked in lockstep (image and invariants)
  std::uint64_t recording_bytes = 0;  ///< size of the recording file (0: kept in memory)
  std::uint64_t recorded_queries = 0;
  std::uint64_t recording_digest = 0;  ///< recording::digest() of the counted run's recording
  /// The replays read an identical recording another experiment of the shared ideal RSA made.
  bool recording_shared = false;
  double load_seconds = 0;     ///< seconds spent reading recording blocks over all replays
  /// What the protocol observed (the row is compute(observed)): to pool the replays of several
  /// RSAs whose recordings are identical (ideal_pool.hpp) and compute their rows again.
  observations observed;
};

/// An RSA to measure, built by the caller (a reference RSA from the registry, or an adapter's),
/// with what of the minimum test output it can show.
struct rsa_under_test {
  rsa::built_rsa built;  ///< name, counted and timed shooters, build seconds
  std::optional<rayprobe::census> census;  ///< S subset; empty for a black box
  std::string census_reason = "the RSA does not expose its data structure";
  bool tests_observable = true;
  std::string tests_reason = "the RSA's intersection tests are not instrumented";
  bool steps_observable = true;
  std::string steps_reason = "the RSA's traversal is not instrumented";
  /// False when the RSA's own tests may round differently from the scene's exact ones (a black
  /// box): the recording then keeps each hit and the replay returns it, still paying for one
  /// exact test, so the application stays in lockstep.
  bool exact_tests = true;
};

/// Checks an estimator name: per-call, sampled:K, batch, or difference (the whole-run difference
/// of a replay with the single tests and one returning the recorded answers without them).
inline void check_estimator(const std::string& e) {
  if (e == "difference") return;
  const rsa::replay_timing t = rsa::replay_timing::parse(e);
  if (t.how == rsa::replay_timing::kind::none || t.how == rsa::replay_timing::kind::skip)
    RAYPROBE_THROW(usage_error("rayprobe.experiment", "'" + e + "' is not an estimator of TMIN_RSA (expected per-call, sampled:K, batch or difference)"));
}

/// Checks a T_IT estimator name: per-call or cost-model.
inline void check_t_it_estimator(const std::string& e) {
  if (e != "per-call" && e != "cost-model")
    RAYPROBE_THROW(usage_error("rayprobe.experiment", "unknown T_IT estimator '" + e +
                                                          "' (expected per-call or cost-model)"));
}

/// How a T_IT estimator works, for a report's settings.
inline std::string t_it_estimator_text(const std::string& e) {
  return e == "per-call" ? "per-call: the RSA's own tests timed by cycle-counter timers, read cost subtracted"
                         : "cost model: N_succ*C_succ + N_fail*C_fail";
}

/// What the shadow replays test, for a report's settings.
inline std::string occluder_text(bool nearest) {
  return nearest ? "the nearest object on the shadow ray (the same occluder for every RSA)"
                 : "the occluder the RSA met first (TMIN_RSA may differ between RSAs)";
}

namespace detail {

/// Seconds per failing test: the kept rays against other objects, keeping the tests that fail.
inline double failing_test_seconds(const scene::prepared_scene& p,
                                   const std::vector<std::vector<rsa::replay_shooter::kept_test>>& kept) {
  using kept_test = rsa::replay_shooter::kept_test;
  return rayprobe::failing_test_seconds(
      kept, p.size(), [&](std::uint32_t other, const kept_test& t) { return !p.occludes(other, t.r); },
      [&](std::uint32_t other, const kept_test& t) {
        scene::hit h;
        return rsa::single_test(p, other, t.r, h);
      });
}

}  // namespace detail

/// Runs the experiment for one scene and an RSA built by the caller (`build` is called once,
/// after the "build" progress note).
inline experiment_result run_spd_experiment(const scene::scene& s,
                                            std::shared_ptr<const scene::prepared_scene> prepared,
                                            const std::function<rsa_under_test()>& build,
                                            const experiment_settings& st = {}) {
  auto note = [&](const char* phase, int i, int n) {
    if (st.progress) st.progress(phase, i, n);
  };
  check_estimator(st.estimator);
  check_t_it_estimator(st.t_it_estimator);
  const bool difference = st.estimator == "difference";
  const rsa::replay_timing timing = rsa::replay_timing::parse(difference ? "skip" : st.estimator);
  if (st.clock != "wall" && st.clock != "thread-cpu")
    RAYPROBE_THROW(usage_error("rayprobe.experiment", "unknown clock '" + st.clock + "' (expected wall or thread-cpu)"));
  const bool cpu = st.clock == "thread-cpu";
  const unsigned run_threads = detail::thread_count(st.tp.threads, spd_units(s, st.tp));
  if (!cpu && run_threads != 1)
    RAYPROBE_THROW(usage_error("rayprobe.experiment", "the wall clock times runs of one thread only (" +
                                                          std::to_string(run_threads) +
                                                          " threads): their figures need the thread-cpu clock"));
  auto run_seconds = [cpu](const spd_result& r) { return cpu ? r.cpu_seconds : r.seconds; };

  (void)cycle_clock::seconds_per_tick();  // its one-off calibration (about 20 ms) before any run
  note("build", 0, 1);
  const std::uint64_t build_cpu0 = process_cpu_clock::now();
  const rsa_under_test under = build();
  const double build_cpu =
      static_cast<double>(process_cpu_clock::now() - build_cpu0) * process_cpu_clock::seconds_per_tick();
  const rsa::built_rsa& built = under.built;
  if (!built.counted || !built.timed)
    RAYPROBE_THROW(usage_error("rayprobe.experiment", "the RSA '" + built.name + "' has no counted or timed shooter"));
  const bool keep_hits = difference || !under.exact_tests;  // replays return the recorded hits

  const std::uint32_t units = spd_units(s, st.tp);
  const int res = spd_resolution(s, st.tp);
  const recording_info info{s.name, scene::scene_fingerprint(s), spd_settings_string(st.tp, res),
                            keep_hits ? rsa::hit_payload_bytes : 0u};
  auto rec = std::make_shared<recording>(info, units);
  std::shared_ptr<const recording> replayed;  // what the replays read: rec or an identical one
  std::unique_ptr<recording_reader> file;  // the recording on disk, when st.recording_file is set
  const std::shared_ptr<shared_ideal> ideal = st.ideal ? st.ideal : std::make_shared<shared_ideal>(prepared, false);
  if (ideal->scene() != prepared)
    RAYPROBE_THROW(usage_error("rayprobe.experiment", "the shared ideal RSA was made over other prepared objects"));

  experiment_result out;
  experiment e;
  e.scene = s.name;
  e.rsa = built.name;
  e.objects = s.objects.size();
  e.census = under.census;
  e.census_reason = under.census_reason;
  e.tests_observable = under.tests_observable;
  e.tests_reason = under.tests_reason;
  e.steps_observable = under.steps_observable;
  e.steps_reason = under.steps_reason;
  e.TB = {cpu ? build_cpu : built.build_seconds};
  e.TB_estimator = cpu ? "process-cpu" : "wall";
  e.TMIN_estimator = difference ? "difference" : timing.name();
  const bool tit_timers = st.t_it_estimator == "per-call" && built.test_timed && under.tests_observable;
  e.T_IT_estimator = tit_timers ? "per-call" : "cost-model";
  e.TR_estimator = cpu ? "thread-cpu" : "wall";

  std::uint64_t replayed_tests = 0;  // single tests per replay: the recorded hits
  std::uint64_t timed_tests = ~0ull;  // fewest tests timed one by one in a replay (per-call, sampled)
  double probe_seconds = 0;          // a cycle-counter read pair (per-call, sampled)
  double c_fail = -1;                // seconds per failing test, measured once
  std::uint64_t unconfirmed = 0;     // occluded shadow rays without a nearest object

  e.counted_run = [&] {
    auto recorder = std::make_shared<rsa::recording_shooter>(built.counted, *rec,
                                                             st.nearest_occluder ? built.timed : nullptr);
    out.counted = trace_spd(s, *recorder, st.tp);
    unconfirmed = recorder->unconfirmed_occluders();
    for (std::uint32_t u = 0; u < rec->units(); ++u)
      for (const auto& x : rec->unit(u)) replayed_tests += x.id >= 0;
    out.recorded_queries = rec->queries();
    out.recording_digest = rec->digest();
    if (!st.recording_file.empty()) {  // to disk, then out of memory: replays stream the file
      write_recording(*rec, st.recording_file);
      rec.reset();
      file = std::make_unique<recording_reader>(st.recording_file);
      file->expect(info);
      out.recording_bytes = std::filesystem::file_size(st.recording_file);
    } else {
      replayed = ideal->adopt(rec, &out.recording_shared);
      rec.reset();  // an identical copy is not kept twice
    }
    e.events["tir"] = out.counted.counts.tir;
    return out.counted.counts.invariants();
  };
  spd_settings quiet = st.tp;
  quiet.progress = nullptr;
  e.timed_run = [&] {
    const spd_result r = trace_spd(s, *built.timed, quiet);
    return timed_times{run_seconds(r), -1, r.seconds};
  };
  auto check_lockstep = [&](const spd_result& r, const char* what) {
    if (r.counts != out.counted.counts)
      RAYPROBE_THROW(divergence_error("rayprobe.experiment", std::string(what) + " of " + s.name + ": invariants " +
                                                               r.counts.str() + ", recorded " + out.counted.counts.str()));
    if (r.picture.rgb != out.counted.picture.rgb)
      RAYPROBE_THROW(divergence_error("rayprobe.experiment",
                                      std::string(what) + " of " + s.name + ": the image differs from the recorded run's"));
  };
  bool checked = false;  // the first replay checks every query's fingerprint; later ones need not
  auto make_replayer = [&] { return file ? std::make_unique<replayer>(*file) : std::make_unique<replayer>(*replayed); };
  const bool recorded_hits = !under.exact_tests;
  auto replay_here = [&](rsa::replay_timing how, double* tmin) {  // a replay, on this thread
    if (!checked) {
      auto rp = make_replayer();
      const rsa::replay_shooter shooter(prepared, *rp, {}, recorded_hits, units, true);
      check_lockstep(trace_spd(s, shooter, quiet), "checked replay");
      rp->finish();
      out.load_seconds += rp->load_seconds();
      checked = true;
      ++out.replays;
    }
    auto rp = make_replayer();
    rsa::replay_shooter shooter(prepared, *rp, how, recorded_hits, units, false, &ideal->kept());
    shooter.retime_on(run_threads);  // the batch re-timed under the run's own contention
    shooter.reset();
    spd_result r = trace_spd(s, shooter, quiet);
    rp->finish();
    check_lockstep(r, how.how == rsa::replay_timing::kind::none ? "replay" : "timed replay");  // after the timing
    out.load_seconds += rp->load_seconds();
    // block reads are not the application's (a wall-clock run has one thread: one reader)
    r.seconds = std::max(0.0, run_seconds(r) - (cpu ? rp->load_cpu_seconds() : rp->load_seconds()));
    ++out.replays;
    if (tmin) *tmin = shooter.tmin_seconds();
    if (how.how == rsa::replay_timing::kind::per_call || how.how == rsa::replay_timing::kind::sampled) {
      timed_tests = std::min(timed_tests, shooter.timed_tests());
      probe_seconds = shooter.overhead_ticks() * cycle_clock::seconds_per_tick();
    }
    if (c_fail < 0 && how.how == rsa::replay_timing::kind::batch)
      c_fail = detail::failing_test_seconds(*prepared, shooter.kept());
    return r;
  };
  // Every replay runs on the scene's ideal RSA's thread, its batch kept in the ideal RSA's memory.
  auto replay = [&](rsa::replay_timing how, double* tmin) {
    spd_result r;
    ideal->run([&] { r = replay_here(how, tmin); });
    return r;
  };
  e.replay_run = [&] {
    replay_times t;
    const spd_result r = replay({}, nullptr);  // TR_MIN: no timer in the loop
    t.TR_MIN = r.seconds;
    t.invariants = r.counts.invariants();
    if (difference) {  // the same replay without the tests: TMIN_RSA = TR_MIN - TR_skip
      const spd_result skip = replay(timing, nullptr);
      t.TMIN_RSA = t.TR_MIN - skip.seconds;
    } else {
      replay(timing, &t.TMIN_RSA);  // TMIN_RSA by the estimator, in a run of its own
    }
    return t;
  };
  bool tit_fallback = false;  // per-call timed no test: the RSA's tests bypass its Counts
  auto cost_model = [&](const counts& c, double tmin) {
    if (replayed_tests == 0 || tmin <= 0) return -1.0;  // no successful test to cost, or a noise-level TMIN_RSA
    if (c_fail < 0) replay(rsa::replay_timing::parse("batch"), nullptr);  // keeps the rays for C_fail
    return t_it_cost_model(c, tmin, replayed_tests, c_fail);
  };
  // Per-call: a run of the RSA with its tests timed, after the repeat's timed and replay runs.
  auto per_call_tit = [&](const counts& c, double tmin) {
    const double tests = static_cast<double>(c[counter::tests]);
    if (tests == 0) return 0.0;
    if (!tit_fallback) {
      const counts_since window;
      (void)trace_spd(s, *built.test_timed, quiet);
      const double t = test_time_seconds(window.elapsed(), tests);
      if (t >= 0) return t;
      tit_fallback = true;
    }
    return cost_model(c, tmin);
  };
  if (under.tests_observable)
    e.t_it_model = [&](const counts& c, double tmin) { return tit_timers ? per_call_tit(c, tmin) : cost_model(c, tmin); };

  protocol_settings p;
  p.repeats = st.repeats;
  p.warmup = st.warmup;
  p.max_cv = st.max_cv;
  p.summary = st.summary;
  p.progress = st.progress;
  observations o = observe(e, p);
  // Where per-call or sampled timing cannot be trusted, say so on TMIN_RSA (docs/estimators.md).
  const double tmin_median = figure::median_of(o.TMIN_RSA);
  if (probe_seconds > 0 && !o.TMIN_RSA.empty() && replayed_tests > 0) {
    const double per_test = tmin_median / static_cast<double>(replayed_tests);
    if (per_test < 2 * probe_seconds)
      o.TMIN_flags.push_back("tests cheaper than two timer reads (" + rayprobe::number::fixed(per_test * 1e9, 1) +
                             " ns against " + rayprobe::number::fixed(probe_seconds * 1e9, 1) +
                             " ns): " + timing.name() + " timing unreliable");
    if (timed_tests != ~0ull && timed_tests < 100)
      o.TMIN_flags.push_back("only " + std::to_string(timed_tests) + " tests timed in a replay: " +
                             timing.name() + " extrapolates from too few");
  }
  if (tit_fallback) {
    o.T_IT_estimator = "cost-model";
    o.notes.push_back("T_IT by the cost model: per-call timers saw none of the RSA's tests (they do not reach its Counts)");
  }
  o.notes.push_back("TP " + out.counted.settings + ", " + std::to_string(run_threads) + " thread(s)");
  if (st.nearest_occluder && unconfirmed)
    o.notes.push_back(std::to_string(unconfirmed) +
                      " occluded shadow ray(s) with no nearest object found: their replays test the occluder the RSA met");
  if (!st.nearest_occluder)
    o.notes.push_back("shadow replays test " + occluder_text(false));
  if (recorded_hits)
    o.notes.push_back("replay returns the recorded hits (the RSA's tests round differently from the exact ones)");
  if (file)
    o.notes.push_back("recording streamed from " + st.recording_file + " (" + std::to_string(out.recording_bytes) +
                      " bytes; block reads kept out of TR_MIN)");
  out.row = compute(o);
  out.observed = std::move(o);
  return out;
}

/// Runs the experiment for one scene and one RSA spec of the registry (e.g. "kdtree",
/// "grid:rule=woo,D=1").
inline experiment_result run_spd_experiment(const scene::scene& s,
                                            std::shared_ptr<const scene::prepared_scene> prepared,
                                            const std::string& rsa_spec,
                                            const experiment_settings& st = {}) {
  return run_spd_experiment(
      s, prepared,
      [&]() -> rsa_under_test {
        rsa_under_test u;
        u.built = rsa::build(rsa_spec, prepared, &s);
        u.census = u.built.census;
        return u;
      },
      st);
}

}  // namespace rayprobe::tp
