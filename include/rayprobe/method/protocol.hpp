#pragma once
/// \file method/protocol.hpp
/// The experiment protocol (DESIGN.md "count in one run, time in another"): for a scene, a TP and
/// an RSA — build (TB) → counted run that also records (S, D, invariants) → timed runs (TR) and
/// replay runs of the ideal RSA (TR_MIN, TMIN_RSA), interleaved and repeated → one row of the
/// minimum test output, with consistency checks between the runs.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "../probe/census.hpp"
#include "../probe/counters.hpp"
#include "../probe/error.hpp"
#include "../probe/test_timing_counts.hpp"
#include "minimum_test_output.hpp"
#include "number.hpp"

namespace rayprobe {

/// What one replay run of the ideal RSA measured.
struct replay_times {
  double TR_MIN = 0;    ///< seconds of the whole replay run (TMIN_RSA + TAPP)
  double TMIN_RSA = 0;  ///< seconds in the single tests, by the experiment's estimator
  counts invariants;    ///< queries issued and hit by kind, as the TP saw them
};

/// What one timed run measured.
struct timed_times {
  double TR = 0;     ///< seconds of the execution phase, on the row's time base
  double T_IT = -1;  ///< seconds in intersection tests, when the run can tell (< 0: not measured)
  /// Wall-clock seconds of the run, the parallel speed (< 0: not measured); never in a ratio.
  double wall = -1;
};

/// The runs of one experiment, as callables the testbed (or a user's renderer) provides.
struct experiment {
  std::string scene, rsa;
  std::uint64_t objects = 0;
  std::optional<rayprobe::census> census;
  std::string census_reason = "the RSA does not expose its data structure";
  bool tests_observable = true, steps_observable = true;
  std::string tests_reason = "the RSA's intersection tests are not instrumented";
  std::string steps_reason = "the RSA's traversal is not instrumented";
  std::vector<double> TB;  ///< build times, measured by the caller (one per build)

  /// The counted run; records the ideal RSA's answers. Returns the TP's invariants (queries by
  /// kind).
  std::function<counts()> counted_run;
  /// One timed run of the real RSA, counters compiled out.
  std::function<timed_times()> timed_run;
  /// One replay run of the ideal RSA.
  std::function<replay_times()> replay_run;
  /// Optional: T_IT of a repeat by the experiment's T_IT estimator (a cost model, or a run of
  /// its own), given the counted run's counts and that repeat's TMIN_RSA; called after the
  /// repeat's replay, when timed_run does not measure T_IT.
  std::function<double(const counts&, double)> t_it_model;

  /// The counted run must count at least one traversal step (when steps are observable) and one
  /// test (when tests are): a renderer's probe sets it, where zero means hooks compiled out or a
  /// traversal compiled twice (see observe).
  bool expect_counts = false;

  std::string TB_estimator = "wall";
  std::string TR_estimator = "wall";
  std::string TMIN_estimator;
  std::string T_IT_estimator;
  std::map<std::string, std::uint64_t> events;
  std::vector<std::string> notes;
};

/// How many repeats, when to flag, and where progress goes.
struct protocol_settings {
  int repeats = 5;
  /// Timed runs and replays made before the repeats and discarded. The first runs of a process
  /// pay for what later ones find ready — the allocator's fresh pages (on a virtual machine,
  /// about 2300 page faults costing 21–29 ms in an SPD run of 27 ms), lazy initialisations — and
  /// that would fall on the first repeat alone.
  int warmup = 1;
  double max_cv = 0.05;
  /// The value that summarises each time figure's repeats.
  repeat_summary summary = repeat_summary::median;
  /// Called before each phase: (phase, repeat, repeats); phase is "counted", "warm-up" (repeat:
  /// the warm-up's number), "timed" or "replay".
  std::function<void(const char*, int, int)> progress;
};

namespace detail {
inline bool same_invariants(const counts& a, const counts& b) {
  for (auto k : all_query_kinds)
    if (a.issued(k) != b.issued(k) || a.hits(k) != b.hits(k)) return false;
  return true;
}
// The counters a timed run or a replay must leave as they were.
inline std::string counted_in(const counts& d) {
  std::string s;
  for (counter c : {counter::steps, counter::tests, counter::nodes_created, counter::nodes_deleted})
    if (d[c]) s += (s.empty() ? "" : ", ") + std::to_string(d[c]) + " " + name(c);
  if (d.queries()) s += (s.empty() ? "" : ", ") + std::to_string(d.queries()) + " queries";
  return s;
}
/// The error of a run whose output hash differs from the counted run's.
[[noreturn]] inline void different_output(const std::string& run, std::uint64_t got,
                                          std::uint64_t counted) {
  RAYPROBE_THROW(divergence_error(
      "rayprobe.measure",
      run + "'s output hash " + number::hex64(got) + " differs from the counted run's " +
          number::hex64(counted) +
          ": the render is not deterministic (seed its random numbers at the start of each "
          "render) or the hit the single test fills differs from the RSA's"));
}
inline std::string invariants_text(const counts& c) {
  std::string s;
  for (auto k : all_query_kinds) {
    if (!s.empty()) s += ", ";
    s += std::string(name(k)) + " " + std::to_string(c.issued(k)) + "/" + std::to_string(c.hits(k));
  }
  return s;
}
}  // namespace detail

/// Runs the protocol and returns what it observed, for compute() (or for pooling the ideal RSA's
/// replays of several RSAs first, ideal_pool.hpp). A replay whose invariants differ from the
/// counted run's is a divergence: it throws, and nothing is observed from it.
inline observations observe(const experiment& e, const protocol_settings& p = {}) {
  if (!e.counted_run || !e.timed_run || !e.replay_run)
    RAYPROBE_THROW(usage_error("rayprobe.protocol",
                               "an experiment needs counted_run, timed_run and replay_run"));
  if (p.repeats < 1) RAYPROBE_THROW(usage_error("rayprobe.protocol", "repeats must be >= 1"));
  if (p.warmup < 0) RAYPROBE_THROW(usage_error("rayprobe.protocol", "warm-up runs must be >= 0"));
  auto note = [&](const char* phase, int i) {
    if (p.progress) p.progress(phase, i, p.repeats);
  };
  observations o;
  o.scene = e.scene;
  o.rsa = e.rsa;
  o.objects = e.objects;
  o.census = e.census;
  o.census_reason = e.census_reason;
  o.tests_observable = e.tests_observable;
  o.tests_reason = e.tests_reason;
  o.steps_observable = e.steps_observable;
  o.steps_reason = e.steps_reason;
  o.TB = e.TB;
  o.TB_estimator = e.TB_estimator;
  o.TR_estimator = e.TR_estimator;
  o.TMIN_estimator = e.TMIN_estimator;
  o.T_IT_estimator = e.T_IT_estimator;
  o.max_cv = p.max_cv;
  o.summary = p.summary;
  note("counted", 0);
  counts_since window;
  const counts tp_invariants = e.counted_run();
  o.counted = window.elapsed();
  o.events = e.events;  // the counted run may add the TP's events
  o.notes = e.notes;
  if (e.expect_counts && o.counted.queries() > 0) {
    const bool no_steps = e.steps_observable && o.counted[counter::steps] == 0;
    const bool no_tests = e.tests_observable && o.counted[counter::tests] == 0;
    if (no_steps || no_tests)
      RAYPROBE_THROW(usage_error(
          "rayprobe.protocol", std::string("the counted run made ") +
                                   std::to_string(o.counted.queries()) +
                                   " queries but counted no " +
                                   (no_steps && no_tests ? "traversal step and no intersection test"
                                    : no_steps           ? "traversal step"
                                                         : "intersection test") +
                                   ": the hooks are compiled out where the traversal is "
                                   "(RAYPROBE_ENABLE=0 in its file), or the "
                                   "traversal is an inline function compiled in files with "
                                   "RAYPROBE_ENABLE=0 and =1 and the linker kept "
                                   "the hooks-off copy (one definition rule: compile every file "
                                   "with the same RAYPROBE_ENABLE and let "
                                   "the probe's phase switch the hooks off)"));
  }
  if (!detail::same_invariants(tp_invariants, o.counted))
    RAYPROBE_THROW(divergence_error(
        "rayprobe.protocol", "the RSA's counted queries (" + detail::invariants_text(o.counted) +
                                 ") differ from the TP's (" +
                                 detail::invariants_text(tp_invariants) + ")"));
  auto check_replay = [&](const replay_times& r, const std::string& which) {
    if (!detail::same_invariants(r.invariants, tp_invariants))
      RAYPROBE_THROW(divergence_error(
          "rayprobe.protocol", which + " issued " + detail::invariants_text(r.invariants) +
                                   ", the counted run " + detail::invariants_text(tp_invariants)));
  };
  // A timed run or a replay counts nothing: its hooks are off or compiled out.
  auto uncounted = [&](auto&& run, const std::string& which) {
    const counts_since w;
    auto r = run();
    const std::string c = detail::counted_in(w.elapsed());
    if (!c.empty())
      RAYPROBE_THROW(
          usage_error("rayprobe.protocol", which + " counted " + c +
                                               ": it must count nothing (a hook that ignores the "
                                               "run-time switch, or counts committed by hand)"));
    return r;
  };
  auto timed = [&](const std::string& which) {
    return uncounted([&] { return e.timed_run(); }, which);
  };
  auto replay = [&](const std::string& which) {
    const replay_times r = uncounted([&] { return e.replay_run(); }, which);
    check_replay(r, which);
    return r;
  };
  for (int w = 0; w < p.warmup; ++w) {  // discarded: the first runs' one-off costs
    note("warm-up", w);
    (void)timed("warm-up timed run " + std::to_string(w + 1));
    (void)replay("warm-up replay " + std::to_string(w + 1));
  }
  bool all_tit = true;
  std::vector<double> tit;
  for (int i = 0; i < p.repeats; ++i) {  // interleaved, so slow drift affects both alike
    note("timed", i);
    const timed_times t = timed("timed run " + std::to_string(i + 1));
    o.TR.push_back(t.TR);
    if (t.wall >= 0) o.TR_wall.push_back(t.wall);
    if (t.T_IT >= 0) tit.push_back(t.T_IT);
    note("replay", i);
    const replay_times r = replay("replay " + std::to_string(i + 1));
    o.TR_MIN.push_back(r.TR_MIN);
    o.TMIN_RSA.push_back(r.TMIN_RSA);
    if (t.T_IT < 0 && e.t_it_model) {
      const double m = e.t_it_model(o.counted, r.TMIN_RSA);
      if (m >= 0) {
        tit.push_back(m);
        continue;
      }
      if (all_tit)
        o.T_IT_reason =
            r.TMIN_RSA <= 0
                ? "the T_IT cost model needs TMIN_RSA > 0; repeat " + std::to_string(i + 1) +
                      " measured " + rayprobe::number::fixed(r.TMIN_RSA * 1e3, 4) + " ms"
                : "the T_IT cost model gave no value in repeat " + std::to_string(i + 1);
    }
    if (t.T_IT < 0) all_tit = false;
  }
  if (all_tit) o.T_IT = tit;
  return o;
}

/// T_IT by the cost model N_succ·C_succ + N_fail·C_fail: C_succ is TMIN_RSA over the `replayed`
/// single tests (each met its object), C_fail the measured seconds of a failing test; the
/// successes and failures are the counted run's `c`. Negative (no value) without a replayed test
/// or with TMIN_RSA <= 0.
inline double t_it_cost_model(const counts& c, double tmin, std::uint64_t replayed, double c_fail) {
  if (replayed == 0 || tmin <= 0) return -1;
  const double c_succ = tmin / static_cast<double>(replayed);
  const double n_succ = static_cast<double>(c[counter::successes]);
  const double n_fail = static_cast<double>(c[counter::tests] - c[counter::successes]);
  return n_succ * c_succ + n_fail * c_fail;
}

/// Above this share of the timed intervals made by the reads, per-call T_IT is the small
/// difference of two large sums: an error of x in the read's in-context cost (which differs
/// from one RSA's loop to another's by a factor of up to four) moves T_IT by more than x.
inline constexpr double max_read_share = 0.5;

/// The flag for YRAT of a per-call T_IT whose timers' reads made more than max_read_share of
/// the intervals they timed; empty when they did not.
inline std::string t_it_timer_flag(const test_time_estimate& e) {
  if (!(e.read_share > max_read_share)) return {};
  return "the timers' reads made " + number::fixed(e.read_share * 100, 0) +
         "% of the timed intervals (a test " + number::fixed(e.test_ticks, 1) + " ticks, a read " +
         number::fixed(e.read_ticks, 1) +
         " in context): the tests are too short for per-call timers, T_IT uncertain";
}

/// The per-call T_IT of an experiment's repeats: each repeat's estimate taken, and the flag of
/// the repeat whose reads made the largest share of what they timed. A repeat that timed no test
/// ends per-call timing: the cost model gives T_IT from then on (fell_back()).
class per_call_timing {
 public:
  /// The repeat's T_IT in seconds (negative: nothing timed, for the cost model to take over).
  double take(const test_time_estimate& e) {
    if (e.seconds < 0) fell_back_ = true;
    if (e.seconds >= 0 && (worst_.seconds < 0 || e.read_share > worst_.read_share)) worst_ = e;
    return e.seconds;
  }
  /// True once a repeat's timers timed no test (the RSA's tests do not reach the hooks).
  bool fell_back() const { return fell_back_; }
  /// Flags YRAT where some repeat's timers were dominated by their reads.
  void flag(observations& o) const {
    const std::string f = t_it_timer_flag(worst_);  // none before a repeat was timed
    if (!f.empty()) o.T_IT_flags.push_back(f);
  }

 private:
  test_time_estimate worst_;  ///< the repeat with the largest read share (seconds < 0: none yet)
  bool fell_back_ = false;
};

/// Runs the protocol and computes the row: compute(observe(e, p)).
inline minimum_test_output run_experiment(const experiment& e, const protocol_settings& p = {}) {
  return compute(observe(e, p));
}

}  // namespace rayprobe
