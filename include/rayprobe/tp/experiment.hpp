#pragma once
/// \file tp/experiment.hpp
/// One experiment of the method on the SPD testing procedure: a scene and an RSA spec through the
/// core protocol — build (TB), counted run that records the ideal RSA, interleaved timed runs (TR)
/// and replay runs (TR_MIN, and TMIN_RSA by the chosen estimator) — giving one row of the minimum
/// test output. Replays must reproduce the counted run's invariants and image exactly; the first
/// replay also checks every query's fingerprint, untimed, so the timed replays carry no hashing.
///
/// T_IT by one of two estimators (experiment_settings::t_it; none leaves YRAT undefined):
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
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "../method/protocol.hpp"
#include "../method/recording_file.hpp"
#include "../probe/clock.hpp"
#include "../probe/recording.hpp"
#include "../probe/retime.hpp"
#include "../probe/timer.hpp"
#include "../rsa/ideal.hpp"
#include "../rsa/registry.hpp"
#include "../scene/fingerprint.hpp"
#include "../scene/prepared.hpp"
#include "settings.hpp"
#include "shared_ideal.hpp"
#include "spd_tracer.hpp"
#include "work_units.hpp"

namespace rayprobe::tp {

/// Settings of an SPD experiment.
struct experiment_settings {
  spd_settings tp;  ///< the testing procedure (threads apply to every run)
  int repeats = 5;  ///< timed and replay runs
  int warmup = 1;   ///< discarded timed runs and replays before them
  /// Build the RSA once before the build that is timed (TB), and discard it: the timed build
  /// then runs in memory the process already has, as every RSA's does, and not in pages the
  /// kernel hands out anew (on a virtual machine 8 µs a 4 KiB page) only to the first RSA built
  /// on a scene. `build` is then called twice.
  bool warm_build = false;
  /// TMIN_RSA: batch (default: see docs/estimators.md), per-call, sampled:K or difference.
  spd_tmin_estimator estimator;
  /// T_IT: per-call (default: docs/estimators.md), cost-model (see the file comment) or none.
  t_it_estimator t_it = t_it_estimator::per_call;
  double max_cv = 0.05;  ///< flag time figures whose spread exceeds this
  /// The value that summarises each time figure's repeats (the median, or the fastest repeat).
  repeat_summary summary = repeat_summary::median;
  /// The row's time base. "thread-cpu" (default): every time — TR, TR_MIN, TMIN_RSA, T_IT, TB —
  /// is work, CPU time summed over the threads that did it, so the ratios do not change with the
  /// thread count and a preemption on a shared machine costs a run nothing. "wall": the steady
  /// clock around TR, TR_MIN and TB, for runs of one thread only (on several threads a run's wall
  /// time and its tests' summed time are two bases). Either way the timed runs' wall time is
  /// kept as TR_wall, the parallel speed.
  run_clock clock = run_clock::thread_cpu;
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
  spd_result counted;                 ///< invariants, image and settings of the counted run
  std::uint64_t replays = 0;          ///< replay runs checked in lockstep (image and invariants)
  std::uint64_t recording_bytes = 0;  ///< size of the recording file (0: kept in memory)
  std::uint64_t recorded_queries = 0;
  std::uint64_t recording_digest = 0;  ///< recording::digest() of the counted run's recording
  /// The replays read an identical recording another experiment of the shared ideal RSA made.
  bool recording_shared = false;
  double load_seconds = 0;  ///< seconds spent reading recording blocks over all replays
  /// What the protocol observed (the row is compute(observed)): to pool the replays of several
  /// RSAs whose recordings are identical (ideal_pool.hpp) and compute their rows again.
  observations observed;
};

/// An RSA to measure, built by the caller (a reference RSA from the registry, or an adapter's),
/// with what of the minimum test output it can show.
struct rsa_under_test {
  rsa::built_rsa built;                    ///< name, counted and timed shooters, build seconds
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

namespace detail {

/// Seconds per failing test: the kept rays against other objects, keeping the tests that fail.
inline double failing_test_seconds(
    const scene::prepared_scene& p,
    const std::vector<std::vector<rsa::replay_shooter::kept_test>>& kept) {
  using kept_test = rsa::replay_shooter::kept_test;
  return rayprobe::failing_test_seconds(
      kept, p.size(),
      [&](std::uint32_t other, const kept_test& t) { return !p.occludes(other, t.r); },
      [&](std::uint32_t other, const kept_test& t) {
        scene::hit h;
        return rsa::single_test(p, other, t.r, h);
      });
}

/// One SPD experiment under way: the RSA's build, its counted run (the recording), timed runs and
/// replays of the ideal RSA, and T_IT, as the protocol (method/protocol.hpp) calls for them.
class spd_experiment {
 public:
  spd_experiment(const scene::scene& s, std::shared_ptr<const scene::prepared_scene> prepared,
                 const experiment_settings& st)
      : s_(s),
        prepared_(std::move(prepared)),
        st_(st),
        timing_(st.estimator.timing()),
        difference_(st.estimator.how == spd_tmin_estimator::kind::difference),
        cpu_(st.clock == run_clock::thread_cpu),
        run_threads_(thread_count(st.tp.threads, spd_units(s, st.tp))),
        units_(spd_units(s, st.tp)),
        ideal_(st.ideal ? st.ideal : std::make_shared<shared_ideal>(prepared_, false)) {
    if (!cpu_ && run_threads_ != 1)
      RAYPROBE_THROW(usage_error("rayprobe.experiment",
                                 "the wall clock times runs of one thread only (" +
                                     std::to_string(run_threads_) +
                                     " threads): their figures need the thread-cpu clock"));
    if (ideal_->scene() != prepared_)
      RAYPROBE_THROW(usage_error("rayprobe.experiment",
                                 "the shared ideal RSA was made over other prepared objects"));
    checked_tp_ = st.tp;
    checked_tp_.progress = nullptr;
    timed_tp_ = checked_tp_;
    timed_tp_.make_image = false;
  }

  /// The whole experiment: `build` is called once (twice with warm_build), after the "build"
  /// progress note.
  experiment_result run(const std::function<rsa_under_test()>& build) {
    (void)cycle_clock::seconds_per_tick();  // its one-off calibration (about 20 ms) before any run
    build_rsa(build);
    protocol_settings p;
    p.repeats = st_.repeats;
    p.warmup = st_.warmup;
    p.max_cv = st_.max_cv;
    p.summary = st_.summary;
    p.progress = st_.progress;
    bind_protocol_experiment();
    observations o = observe(e_, p);
    annotate(o);
    out_.row = compute(o);
    out_.observed = std::move(o);
    return std::move(out_);
  }

 private:
  double run_seconds(const spd_result& r) const { return cpu_ ? r.cpu_seconds : r.seconds; }

  // The build (TB on the row's time base), and the recording the counted run will fill.
  void build_rsa(const std::function<rsa_under_test()>& build) {
    if (st_.progress) st_.progress("build", 0, 1);
    if (st_.warm_build) (void)build();  // discarded, its memory given back before the timed build
    const std::uint64_t cpu0 = process_cpu_clock::now();
    under_ = build();
    build_cpu_ = static_cast<double>(process_cpu_clock::now() - cpu0) *
                 process_cpu_clock::seconds_per_tick();
    const rsa::built_rsa& built = under_.built;
    if (!built.counted || !built.timed)
      RAYPROBE_THROW(usage_error("rayprobe.experiment",
                                 "the RSA '" + built.name + "' has no counted or timed shooter"));
    recorded_hits_ = !under_.exact_tests;
    const bool keep_hits = difference_ || recorded_hits_;  // replays return the recorded hits
    info_ = {s_.name, scene::scene_fingerprint(s_),
             spd_settings_string(st_.tp, spd_resolution(s_, st_.tp)),
             keep_hits ? rsa::hit_payload_bytes : 0u};
    rec_ = std::make_shared<recording>(info_, units_);
  }

  // What the protocol runs: the row's fixed figures and the runs, bound to this experiment.
  void bind_protocol_experiment() {
    const rsa::built_rsa& built = under_.built;
    experiment& e = e_;
    e.scene = s_.name;
    e.rsa = built.name;
    e.objects = s_.objects.size();
    e.census = under_.census;
    e.census_reason = under_.census_reason;
    e.tests_observable = under_.tests_observable;
    e.tests_reason = under_.tests_reason;
    e.steps_observable = under_.steps_observable;
    e.steps_reason = under_.steps_reason;
    e.TB = {cpu_ ? build_cpu_ : built.build_seconds};
    e.TB_estimator = cpu_ ? "process-cpu" : "wall";
    e.TMIN_estimator = name(st_.estimator);
    tit_timers_ =
        st_.t_it == t_it_estimator::per_call && built.test_timed && under_.tests_observable;
    if (st_.t_it != t_it_estimator::none)
      e.T_IT_estimator = tit_timers_ ? "per-call" : "cost-model";
    e.TR_estimator = cpu_ ? "thread-cpu" : "wall";
    e.counted_run = [this] {
      const counts c = counted_run();
      e_.events["tir"] = out_.counted.counts.tir;
      return c;
    };
    e.timed_run = [this] {
      const spd_result r = trace_spd(s_, *under_.built.timed, timed_tp_);
      return timed_times{run_seconds(r), -1, r.seconds};
    };
    e.replay_run = [this] { return replay_run(); };
    if (under_.tests_observable && st_.t_it != t_it_estimator::none)
      e.t_it_model = [this](const counts& c, double tmin) {
        return tit_timers_ ? per_call_tit(c, tmin) : cost_model(c, tmin);
      };
  }

  // The counted run records the ideal RSA; the recording then goes to disk or to the ideal RSA.
  counts counted_run() {
    const rsa::built_rsa& built = under_.built;
    auto recorder = std::make_shared<rsa::recording_shooter>(
        built.counted, *rec_, st_.nearest_occluder ? built.timed : nullptr);
    out_.counted = trace_spd(s_, *recorder, st_.tp);
    unconfirmed_ = recorder->unconfirmed_occluders();
    for (std::uint32_t u = 0; u < rec_->units(); ++u)
      for (const auto& x : rec_->unit(u)) replayed_tests_ += x.id >= 0;
    out_.recorded_queries = rec_->queries();
    out_.recording_digest = rec_->digest();
    if (!st_.recording_file.empty()) {  // to disk, then out of memory: replays stream the file
      write_recording(*rec_, st_.recording_file);
      rec_.reset();
      file_ = std::make_unique<recording_reader>(st_.recording_file);
      file_->expect(info_);
      out_.recording_bytes = std::filesystem::file_size(st_.recording_file);
    } else {
      replayed_ = ideal_->adopt(rec_, &out_.recording_shared);
      rec_.reset();  // an identical copy is not kept twice
    }
    return out_.counted.counts.invariants();
  }

  // A replay reproduces the counted run's invariants exactly (the checked replay its image too).
  void check_lockstep(const spd_result& r, const char* what) const {
    if (r.counts != out_.counted.counts)
      RAYPROBE_THROW(divergence_error(
          "rayprobe.experiment", std::string(what) + " of " + s_.name + ": invariants " +
                                     r.counts.str() + ", recorded " + out_.counted.counts.str()));
  }

  std::unique_ptr<replayer> make_replayer() const {
    return file_ ? std::make_unique<replayer>(*file_) : std::make_unique<replayer>(*replayed_);
  }

  // The first replay checks every query's fingerprint, untimed; later ones need not.
  void checked_replay() {
    auto rp = make_replayer();
    const rsa::replay_shooter shooter(prepared_, *rp, {}, recorded_hits_, units_, true);
    const spd_result r = trace_spd(s_, shooter, checked_tp_);
    check_lockstep(r, "checked replay");
    if (r.picture.rgb != out_.counted.picture.rgb)
      RAYPROBE_THROW(divergence_error(
          "rayprobe.experiment",
          "checked replay of " + s_.name + ": the image differs from the recorded run's"));
    rp->finish();
    out_.load_seconds += rp->load_seconds();
    checked_ = true;
    ++out_.replays;
  }

  // A replay, on this thread: TMIN_RSA by `how` into *tmin, its figures' trust and C_fail noted.
  spd_result replay_here(rsa::replay_timing how, double* tmin) {
    if (!checked_) checked_replay();
    auto rp = make_replayer();
    rsa::replay_shooter shooter(prepared_, *rp, how, recorded_hits_, units_, false,
                                &ideal_->kept());
    shooter.retime_on(run_threads_);  // the batch re-timed under the run's own contention
    shooter.reset();
    spd_result r = trace_spd(s_, shooter, timed_tp_);
    rp->finish();
    check_lockstep(r, how.how == rsa::replay_timing::kind::none
                          ? "replay"
                          : "timed replay");  // after the timing
    out_.load_seconds += rp->load_seconds();
    // block reads are not the application's (a wall-clock run has one thread: one reader)
    r.seconds =
        std::max(0.0, run_seconds(r) - (cpu_ ? rp->load_cpu_seconds() : rp->load_seconds()));
    ++out_.replays;
    if (tmin) *tmin = shooter.tmin_seconds();
    if (how.how == rsa::replay_timing::kind::per_call ||
        how.how == rsa::replay_timing::kind::sampled) {
      timed_tests_ = std::min(timed_tests_, shooter.timed_tests());
      probe_seconds_ = shooter.overhead_ticks() * cycle_clock::seconds_per_tick();
    }
    if (c_fail_ < 0 && how.how == rsa::replay_timing::kind::batch)
      c_fail_ = detail::failing_test_seconds(*prepared_, shooter.kept());
    return r;
  }

  // Every replay runs on the scene's ideal RSA's thread, its batch kept in the ideal RSA's memory.
  spd_result replay(rsa::replay_timing how, double* tmin) {
    spd_result r;
    ideal_->run([&] { r = replay_here(how, tmin); });
    return r;
  }

  // TR_MIN from a replay without a timer in the loop; TMIN_RSA by the estimator, in a run of its
  // own.
  replay_times replay_run() {
    replay_times t;
    const spd_result r = replay({}, nullptr);
    t.TR_MIN = r.seconds;
    t.invariants = r.counts.invariants();
    if (difference_) {  // the same replay without the tests: TMIN_RSA = TR_MIN - TR_skip
      const spd_result skip = replay(timing_, nullptr);
      t.TMIN_RSA = t.TR_MIN - skip.seconds;
    } else {
      replay(timing_, &t.TMIN_RSA);
    }
    return t;
  }

  double cost_model(const counts& c, double tmin) {
    if (replayed_tests_ == 0 || tmin <= 0)
      return -1.0;  // no successful test to cost, or a noise-level TMIN_RSA
    if (c_fail_ < 0)
      replay(rsa::replay_timing::parse("batch"), nullptr);  // keeps the rays for C_fail
    return t_it_cost_model(c, tmin, replayed_tests_, c_fail_);
  }

  // Per-call: a run of the RSA with its tests timed, after the repeat's timed and replay runs.
  double per_call_tit(const counts& c, double tmin) {
    const double tests = static_cast<double>(c[counter::tests]);
    if (tests == 0) return 0.0;
    if (!per_call_.fell_back()) {
      const counts_since window;
      (void)trace_spd(s_, *under_.built.test_timed, timed_tp_);
      const double t = per_call_.take(estimate_test_time(window.elapsed(), tests));
      if (t >= 0) return t;  // else per-call timed no test: the RSA's tests bypass its Counts
    }
    return cost_model(c, tmin);
  }

  // Where per-call or sampled timing cannot be trusted, TMIN_RSA says so (docs/estimators.md);
  // the notes say how the row was made.
  void annotate(observations& o) const {
    const double tmin_median = figure::median_of(o.TMIN_RSA);
    if (probe_seconds_ > 0 && !o.TMIN_RSA.empty() && replayed_tests_ > 0) {
      const double per_test = tmin_median / static_cast<double>(replayed_tests_);
      if (per_test < 2 * probe_seconds_)
        o.TMIN_flags.push_back("tests cheaper than two timer reads (" +
                               rayprobe::number::fixed(per_test * 1e9, 1) + " ns against " +
                               rayprobe::number::fixed(probe_seconds_ * 1e9, 1) +
                               " ns): " + timing_.name() + " timing unreliable");
      if (timed_tests_ != ~0ull && timed_tests_ < 100)
        o.TMIN_flags.push_back("only " + std::to_string(timed_tests_) +
                               " tests timed in a replay: " + timing_.name() +
                               " extrapolates from too few");
    }
    per_call_.flag(o);
    if (per_call_.fell_back()) {
      o.T_IT_estimator = "cost-model";
      o.notes.push_back(
          "T_IT by the cost model: per-call timers saw none of the RSA's tests (they do not reach "
          "its Counts)");
    }
    if (st_.t_it == t_it_estimator::none)
      o.notes.push_back("T_IT not measured (estimator none): YRAT undefined");
    o.notes.push_back("TP " + out_.counted.settings + ", " + std::to_string(run_threads_) +
                      " thread(s)");
    if (st_.nearest_occluder && unconfirmed_)
      o.notes.push_back(std::to_string(unconfirmed_) +
                        " occluded shadow ray(s) with no nearest object found: their replays test "
                        "the occluder the RSA met");
    if (!st_.nearest_occluder) o.notes.push_back("shadow replays test " + occluder_text(false));
    if (recorded_hits_)
      o.notes.push_back(
          "replay returns the recorded hits (the RSA's tests round differently from the exact "
          "ones)");
    if (file_)
      o.notes.push_back("recording streamed from " + st_.recording_file + " (" +
                        std::to_string(out_.recording_bytes) +
                        " bytes; block reads kept out of TR_MIN)");
  }

  const scene::scene& s_;
  std::shared_ptr<const scene::prepared_scene> prepared_;
  const experiment_settings& st_;
  spd_settings checked_tp_;  // the TP's settings without progress, for the checked replay
  // The timed runs' and replays' settings: no image either. Storing it is no ray shooting, and
  // its 9 MB at 512 × 512 were faulted in anew or reused warm by chance, run by run: on two
  // threads tetra:6's TAPP was 0.007-0.031 s.
  spd_settings timed_tp_;
  rsa::replay_timing timing_;  // the replay timing of TMIN_RSA ("skip" for the difference)
  bool difference_;
  bool cpu_;  // the thread-cpu time base
  unsigned run_threads_;
  std::uint32_t units_;
  std::shared_ptr<shared_ideal> ideal_;

  rsa_under_test under_;
  double build_cpu_ = 0;
  bool recorded_hits_ = false;  // replays return the recorded hits (an RSA with float tests)
  bool tit_timers_ = false;     // T_IT by per-call timers
  recording_info info_;
  std::shared_ptr<recording> rec_;
  std::shared_ptr<const recording> replayed_;  // what the replays read: rec_ or an identical one
  std::unique_ptr<recording_reader> file_;  // the recording on disk, when st.recording_file is set
  experiment e_;                            // what the protocol runs
  experiment_result out_;

  std::uint64_t replayed_tests_ = 0;  // single tests per replay: the recorded hits
  std::uint64_t timed_tests_ =
      ~0ull;                       // fewest tests timed one by one in a replay (per-call, sampled)
  double probe_seconds_ = 0;       // a cycle-counter read pair (per-call, sampled)
  double c_fail_ = -1;             // seconds per failing test, measured once
  std::uint64_t unconfirmed_ = 0;  // occluded shadow rays without a nearest object
  bool checked_ = false;           // the checked replay has run
  per_call_timing per_call_;       // per-call: each repeat's estimate, the worst one's flag
};

}  // namespace detail

/// Runs the experiment for one scene and an RSA built by the caller (`build` is called once,
/// twice with st.warm_build, after the "build" progress note).
inline experiment_result run_spd_experiment(const scene::scene& s,
                                            std::shared_ptr<const scene::prepared_scene> prepared,
                                            const std::function<rsa_under_test()>& build,
                                            const experiment_settings& st = {}) {
  return detail::spd_experiment(s, std::move(prepared), st).run(build);
}

/// The RSA `spec` of the registry built over `prepared` (its source scene `s`), with its census.
inline rsa_under_test registry_rsa(const scene::scene& s,
                                   const std::shared_ptr<const scene::prepared_scene>& prepared,
                                   const std::string& spec) {
  rsa_under_test u;
  u.built = rsa::build(spec, prepared, &s);
  u.census = u.built.census;
  return u;
}

/// Runs the experiment for one scene and one RSA spec of the registry (e.g. "kdtree",
/// "grid:rule=woo,D=1").
inline experiment_result run_spd_experiment(const scene::scene& s,
                                            std::shared_ptr<const scene::prepared_scene> prepared,
                                            const std::string& rsa_spec,
                                            const experiment_settings& st = {}) {
  return run_spd_experiment(
      s, prepared, [&]() { return registry_rsa(s, prepared, rsa_spec); }, st);
}

}  // namespace rayprobe::tp
