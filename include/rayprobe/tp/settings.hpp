#pragma once
/// \file tp/settings.hpp
/// The testbed's choices as types, each with the one parser of its text and its name: the
/// estimator of TMIN_RSA of an SPD experiment (a replay timing of the ideal RSA, or the whole-run
/// difference), the time base (run_clock), how the RSAs of one scene are scheduled (run_order)
/// and whether their replays pool into one ideal RSA (ideal_mode). The protocol's own choices
/// (summary, T_IT estimator) are in method/settings.hpp. docs/method.md explains them.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "../method/settings.hpp"
#include "../probe/error.hpp"
#include "../rsa/ideal.hpp"

namespace rayprobe::tp {

/// The estimator of TMIN_RSA of an SPD experiment.
struct spd_tmin_estimator {
  enum class kind {
    batch,      ///< the replayed tests kept and re-timed in tight loops, in CPU time (the default)
    per_call,   ///< a cycle-counter pair around each replayed test, the pair's cost subtracted
    sampled,    ///< per-call timers around every `every`-th test, scaled
    difference  ///< the whole-run difference of a replay and one without its tests
  } how = kind::batch;
  std::uint32_t every = 16;  ///< the sampling period of `sampled`

  /// The replay timing of the ideal RSA that measures it ("skip", the run without tests, for
  /// `difference`).
  rsa::replay_timing timing() const {
    rsa::replay_timing t;
    t.every = every;
    switch (how) {
      case kind::batch:
        t.how = rsa::replay_timing::kind::batch;
        break;
      case kind::per_call:
        t.how = rsa::replay_timing::kind::per_call;
        break;
      case kind::sampled:
        t.how = rsa::replay_timing::kind::sampled;
        break;
      case kind::difference:
        t.how = rsa::replay_timing::kind::skip;
        break;
    }
    return t;
  }
  friend bool operator==(const spd_tmin_estimator& a, const spd_tmin_estimator& b) {
    return a.how == b.how && (a.how != kind::sampled || a.every == b.every);
  }
  friend bool operator!=(const spd_tmin_estimator& a, const spd_tmin_estimator& b) {
    return !(a == b);
  }
};

/// The estimator's name as the rows and the settings lines carry it: "batch", "per-call",
/// "sampled:K" or "difference".
inline std::string name(const spd_tmin_estimator& e) {
  return e.how == spd_tmin_estimator::kind::difference ? "difference" : e.timing().name();
}

/// Parses "batch", "per-call", "sampled:K" (1 <= K <= 1000000) or "difference"; usage_error
/// otherwise.
inline spd_tmin_estimator parse_spd_tmin_estimator(std::string_view s) {
  spd_tmin_estimator e;
  if (s == "difference") {
    e.how = spd_tmin_estimator::kind::difference;
    return e;
  }
  if (s != "batch" && s != "per-call" && s.rfind("sampled:", 0) != 0)
    RAYPROBE_THROW(usage_error("rayprobe.experiment",
                               "unknown estimator '" + std::string(s) +
                                   "' (expected batch, per-call, sampled:K or difference)"));
  const rsa::replay_timing t =
      rsa::replay_timing::parse(std::string(s));  // the sampling period's errors
  switch (t.how) {
    case rsa::replay_timing::kind::batch:
      e.how = spd_tmin_estimator::kind::batch;
      break;
    case rsa::replay_timing::kind::per_call:
      e.how = spd_tmin_estimator::kind::per_call;
      break;
    case rsa::replay_timing::kind::sampled:
      e.how = spd_tmin_estimator::kind::sampled;
      break;
    default:
      RAYPROBE_THROW(
          usage_error("rayprobe.experiment", "'" + std::string(s) +
                                                 "' is not an estimator of TMIN_RSA (expected "
                                                 "per-call, sampled:K, batch or difference)"));
  }
  e.every = t.every;
  return e;
}

/// The time base of an SPD experiment's row.
enum class run_clock {
  thread_cpu,  ///< CPU time summed over the threads of each run; the build's process CPU time
  wall         ///< the steady clock around each run and the build (runs of one thread only)
};

/// How the experiments of several RSAs on one scene are scheduled.
enum class run_order {
  turns,    ///< each on a thread of its own, one repeat each in turn (a slow spell falls on all
            ///< alike)
  sequence  ///< each experiment whole, one after another
};

/// Whose replays make an RSA's TMIN_RSA and TAPP.
enum class ideal_mode {
  pooled,  ///< where the RSAs' recordings of a scene are identical, the replays of all of them
  own      ///< each RSA's own replays
};

inline const char* name(run_clock c) { return c == run_clock::wall ? "wall" : "thread-cpu"; }
inline const char* name(run_order o) { return o == run_order::sequence ? "sequence" : "turns"; }
inline const char* name(ideal_mode m) { return m == ideal_mode::own ? "own" : "pooled"; }

/// The names each parser below accepts, in the order of the enum.
inline std::vector<std::string> run_clock_names() { return {"thread-cpu", "wall"}; }
inline std::vector<std::string> run_order_names() { return {"turns", "sequence"}; }
inline std::vector<std::string> ideal_mode_names() { return {"pooled", "own"}; }

/// "thread-cpu" or "wall"; usage_error otherwise.
inline run_clock parse_run_clock(std::string_view s) {
  if (s == "thread-cpu") return run_clock::thread_cpu;
  if (s == "wall") return run_clock::wall;
  rayprobe::detail::unknown_choice("clock", s, run_clock_names());
}

/// "turns" or "sequence"; usage_error otherwise.
inline run_order parse_run_order(std::string_view s) {
  if (s == "turns") return run_order::turns;
  if (s == "sequence") return run_order::sequence;
  rayprobe::detail::unknown_choice("order", s, run_order_names());
}

/// "pooled" or "own"; usage_error otherwise.
inline ideal_mode parse_ideal_mode(std::string_view s) {
  if (s == "pooled") return ideal_mode::pooled;
  if (s == "own") return ideal_mode::own;
  rayprobe::detail::unknown_choice("ideal RSA", s, ideal_mode_names());
}

/// How a T_IT estimator of an SPD experiment works, for a report's settings.
inline std::string t_it_estimator_text(t_it_estimator e) {
  switch (e) {
    case t_it_estimator::per_call:
      return "per-call: the RSA's own tests timed by cycle-counter timers, read cost subtracted";
    case t_it_estimator::cost_model:
      return "cost model: N_succ*C_succ + N_fail*C_fail";
    case t_it_estimator::none:
      return "not measured";
  }
  return "?";
}

/// What the shadow replays test, for a report's settings.
inline std::string occluder_text(bool nearest) {
  return nearest ? "the nearest object on the shadow ray (the same occluder for every RSA)"
                 : "the occluder the RSA met first (TMIN_RSA may differ between RSAs)";
}

}  // namespace rayprobe::tp
