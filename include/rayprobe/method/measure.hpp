#pragma once
/// \file method/measure.hpp
/// rayprobe::measure: the experiment protocol over a renderer whose query site holds a probe
/// (probe.hpp), in the renderer's own process. Given the renderer's build and render, it runs
///   build (TB) → counted run (S, D, the recording) → checked replay (fingerprints, the recorded
///   objects met again, the tests kept) → warm-up → repeats of [timed run (TR), replay (TR_MIN),
///   TMIN_RSA by the estimator]
/// and returns the row of the minimum test output, with the protocol's checks: every run's
/// queries by kind and output hash equal the counted run's; the counted run counted steps and
/// tests; timed runs and replays counted nothing.
///
/// Time base: the process's CPU time (every thread of the renderer) around each run and the
/// build; the batch estimator's CPU time summed over the threads that re-time it. A renderer's
/// idle threads that spin burn CPU time and are counted as its work.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "../probe/census.hpp"
#include "../probe/clock.hpp"
#include "../probe/counters.hpp"
#include "../probe/error.hpp"
#include "../probe/probe.hpp"
#include "../probe/test_timing_counts.hpp"
#include "../probe/timer.hpp"
#include "machine.hpp"
#include "minimum_test_output.hpp"
#include "protocol.hpp"
#include "report.hpp"
#include "settings.hpp"

namespace rayprobe {

/// What rayprobe::measure needs of a renderer.
struct renderer {
  std::string scene = "scene";  ///< the row's scene name
  std::string rsa = "rsa";      ///< the row's RSA name
  std::uint64_t objects = 0;    ///< N, the scene's objects
  /// Builds the acceleration structure (optional; TB is its process CPU time).
  std::function<void()> build;
  /// One render through the probe, deterministic: it seeds its random numbers at its start. Returns
  /// a hash of its output (e.g. fnv1a64 of the image), or 0 for none; every run's must equal the
  /// first's.
  std::function<std::uint64_t()> render;
  /// The data structure's census (optional; the S subset).
  std::function<rayprobe::census()> census;
  /// A black box's traversal steps or tests may be invisible (no hooks): then reported as such.
  bool steps_observable = true, tests_observable = true;
};

/// How rayprobe::measure runs the protocol: the protocol's settings (repeats, warm-up, max_cv,
/// summary, progress — which is also told of the "build") and the estimators (settings.hpp).
struct measure_settings : protocol_settings {
  tmin_estimator estimator = tmin_estimator::batch;
  /// T_IT by per-call timers (the default; the cost model where they timed no test), the cost
  /// model, or not at all.
  t_it_estimator t_it = t_it_estimator::per_call;
  /// Threads of the batch re-timing (0: as many as made queries in the counted run).
  unsigned threads = 0;
};

namespace detail {

/// The experiment's description of renderer `r` measured with settings `s`: names, the
/// estimators' names, what it can observe.
inline experiment renderer_experiment(const renderer& r, const measure_settings& s) {
  experiment e;
  e.scene = r.scene;
  e.rsa = r.rsa;
  e.objects = r.objects;
  e.expect_counts = true;
  e.steps_observable = r.steps_observable;
  e.tests_observable = r.tests_observable;
  if (!r.census) e.census_reason = "the renderer gave no census of its data structure";
  e.TB_estimator = "process-cpu";
  e.TR_estimator = "process-cpu";
  e.TMIN_estimator = name(s.estimator);
  if (s.t_it == t_it_estimator::per_call) e.T_IT_estimator = "per-call";
  if (s.t_it == t_it_estimator::cost_model)
    e.T_IT_estimator = "cost model: N_succ*C_succ + N_fail*C_fail";
  return e;
}

/// The runs of the protocol on a renderer through a probe, each render's output hash checked
/// against the counted run's.
template <class Probe>
class renderer_runs {
 public:
  renderer_runs(Probe& p, const renderer& r, const measure_settings& s)
      : p_(p), r_(r), s_(s), threads_(s.threads) {}

  /// The counted run, then a checked replay (fingerprints checked, the tests kept for the batch).
  counts counted() {
    p_.begin_count(recording_info{r_.scene, 0, "the renderer's own", 0});
    hash_ = r_.render();
    const probe_run c = p_.end();
    if (threads_ == 0) threads_ = std::max(1u, c.threads);
    p_.begin_replay(replay_kind::checked);
    const std::uint64_t h = r_.render();
    const probe_run k = p_.end();  // a divergent query first: its error names the query
    same_output(h, "the checked replay");
    if (!same_invariants(k.invariants, c.invariants))
      RAYPROBE_THROW(divergence_error("rayprobe.measure",
                                      "the checked replay issued " + invariants_text(k.invariants) +
                                          ", the counted run " + invariants_text(c.invariants)));
    replayed_ = k.replayed;
    return c.invariants;
  }

  timed_times timed() {
    const std::string which = "timed run " + std::to_string(++runs_);
    p_.begin_time();
    stopwatch<steady_clock> wall;
    stopwatch<process_cpu_clock> cpu;
    const std::uint64_t h = r_.render();
    timed_times t;
    t.TR = cpu.seconds();
    t.wall = wall.seconds();
    (void)p_.end();
    same_output(h, which);
    return t;
  }

  replay_times replay() {
    const std::string which = "replay " + std::to_string(runs_);
    replay_times t;
    p_.begin_replay(replay_kind::plain);
    stopwatch<process_cpu_clock> cpu;
    const std::uint64_t h = r_.render();
    t.TR_MIN = cpu.seconds();
    t.invariants = p_.end().invariants;
    same_output(h, which);
    if (s_.estimator == tmin_estimator::batch) {
      t.TMIN_RSA = p_.retime(threads_);
    } else {
      (void)cycle_pair_ticks();  // calibrated before the replay
      p_.begin_replay(replay_kind::per_call);
      const std::uint64_t hp = r_.render();
      (void)p_.end();
      same_output(hp, which + " (per-call timers)");
      t.TMIN_RSA = p_.per_call_seconds();
    }
    return t;
  }

  /// T_IT of a row whose counts are c: by the per-call timers in a run of its own (the cost
  /// model where they timed no test), or by the cost model.
  double t_it(const counts& c, double tmin) {
    if (s_.t_it == t_it_estimator::per_call && !per_call_.fell_back()) {
      const counts_since window;
      p_.begin_time_tests();
      const std::uint64_t h = r_.render();
      (void)p_.end();
      same_output(h, "the T_IT run after " + std::to_string(runs_) + " timed runs");
      const double t = per_call_.take(
          estimate_test_time(window.elapsed(), static_cast<double>(c[counter::tests])));
      if (t >= 0) return t;
    }
    if (c_fail_ < 0) c_fail_ = p_.failing_test_seconds();
    return t_it_cost_model(c, tmin, replayed_, c_fail_);
  }

  /// The per-call T_IT of the repeats (its flag for YRAT; fell_back(): the per-call timers timed
  /// no test and T_IT came from the cost model).
  const per_call_timing& per_call() const { return per_call_; }
  unsigned threads() const { return threads_; }

 private:
  void same_output(std::uint64_t h, const std::string& run) const {
    if (h != hash_) different_output(run, h, hash_);
  }

  Probe& p_;
  const renderer& r_;
  const measure_settings& s_;
  std::uint64_t hash_ = 0, replayed_ = 0;
  unsigned threads_;
  double c_fail_ = -1;
  int runs_ = 0;
  per_call_timing per_call_;  // per-call: each repeat's estimate, the worst one's flag
};

}  // namespace detail

/// The protocol's observations of a renderer through probe `p` (see the file comment).
template <class Probe>
observations observe_renderer(Probe& p, const renderer& r, const measure_settings& s = {}) {
  if (!r.render)
    RAYPROBE_THROW(usage_error("rayprobe.measure", "a renderer needs a render callable"));
  struct restore {  // whatever happens, the probe ends off and the hooks on
    Probe& p;
    ~restore() {
      if (p.phase() != probe_phase::off) {
#if RAYPROBE_HAS_EXCEPTIONS
        try {
          (void)p.end();
        } catch (...) {
        }
#endif
      }
      set_hooks_active(true);
    }
  } guard{p};
  experiment e = detail::renderer_experiment(r, s);
  if (r.build) {
    if (s.progress) s.progress("build", 0, 1);
    set_hooks_active(false);  // the build's time, not its counts
    stopwatch<process_cpu_clock> w;
    r.build();
    e.TB.push_back(w.seconds());
    set_hooks_active(true);
  }
  if (r.census) e.census = r.census();
  detail::renderer_runs<Probe> runs(p, r, s);
  e.counted_run = [&] { return runs.counted(); };
  e.timed_run = [&] { return runs.timed(); };
  e.replay_run = [&] { return runs.replay(); };
  if (s.t_it != t_it_estimator::none && r.tests_observable)
    e.t_it_model = [&](const counts& c, double tmin) { return runs.t_it(c, tmin); };
  else if (s.t_it == t_it_estimator::none)
    e.notes.push_back("T_IT not measured (measure_settings::t_it is none): YRAT undefined");

  observations o = observe(e, s);
  runs.per_call().flag(o);
  if (runs.per_call().fell_back()) {
    o.T_IT_estimator = "cost model: N_succ*C_succ + N_fail*C_fail";
    o.notes.push_back(
        "T_IT by the cost model: the per-call timers timed no test (no RAYPROBE_STEP_LEAF or "
        "elementary RAYPROBE_STEP before the tests, or tests counted without the hooks)");
  }
  o.notes.push_back("batch re-timing on " + std::to_string(std::max(1u, runs.threads())) +
                    " thread(s)");
  return o;
}

/// The row of the minimum test output of a renderer through probe `p`: compute(observe_renderer()).
template <class Probe>
minimum_test_output measure(Probe& p, const renderer& r, const measure_settings& s = {}) {
  return compute(observe_renderer(p, r, s));
}

/// A table of measured rows with the settings lines that say how they were measured.
inline result_table measured_table(std::vector<minimum_test_output> rows, const measure_settings& s,
                                   const std::string& testing_procedure,
                                   std::string title = "Minimum test output") {
  result_table t;
  t.title = std::move(title);
  t.settings = {
      {"testing procedure", testing_procedure},
      {"repeats",
       std::to_string(s.repeats) + " timed runs and " + std::to_string(s.repeats) +
           " replays after " + std::to_string(s.warmup) + " of each discarded (warm-up); " +
           (s.summary == repeat_summary::fastest ? "each time its fastest repeat"
                                                 : "each figure the median of its repeats")},
      {"time base",
       "work: the process's CPU time over each run and the build; the batch re-timing's CPU time "
       "summed over its threads"},
      {"TMIN_RSA",
       std::string(name(s.estimator)) +
           (s.estimator == tmin_estimator::batch
                ? " (the replay's single tests re-timed in tight loops, fastest of three passes)"
                : " (a cycle-counter pair around each replayed test, the pair's cost subtracted)")},
      {"T_IT (YRAT)",
       s.t_it == t_it_estimator::per_call ? "per-call: the RSA's own tests timed between the hooks "
                                            "by cycle-counter reads in a run of "
                                            "their own, a read's cost in context subtracted"
       : s.t_it == t_it_estimator::cost_model
           ? "cost model: N_succ*C_succ + N_fail*C_fail (C_fail: the replay's queries against "
             "other objects)"
           : "not measured"},
      {"machine", rayprobe::machine_text()},
  };
  t.rows = std::move(rows);
  return t;
}

}  // namespace rayprobe
