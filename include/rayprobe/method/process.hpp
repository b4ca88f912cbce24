#pragma once
/// \file method/process.hpp
/// A renderer whose render is a whole process, measured by `rayprobe measure -- CMD ARGS…`: the
/// command starts the renderer once per run of the protocol and gives each run its phase in the
/// environment; in the renderer, a process_run reads it at start, drives the renderer's probe
/// through that phase and, at finish(), writes the run's report for the command to read.
///
///     auto probe = rayprobe::make_probe<query, hit>(...);   // integral object ids (see below)
///     int main() {
///       rayprobe::process_run run(probe, {"balls:4", scene_hash, "my tracer 512x512"});
///       run.build([&] { world.build(); });                // TB; optional
///       run.set_census(census_of(world));                  // the S subset; optional
///       run.set_objects(world.objects());                  // N
///       const std::uint64_t h = run.render([&] { return render_image(); });  // the phase's run
///       run.finish();                                      // the report (nothing when not
///       measured)
///     }
///
/// The environment (set by `rayprobe measure`; without RAYPROBE_PHASE the run is inert: the probe
/// stays off, nothing is written):
///   RAYPROBE_PHASE      count | time | replay | replay-plain | replay-per-call
///   RAYPROBE_REPORT     where the report goes (written whole or not at all)
///   RAYPROBE_RECORDING  the recording: written by the counted run, read by every replay
///   RAYPROBE_THREADS    threads of a replay's batch re-timing (the counted run's, by default 1)
///   RAYPROBE_RUN        the run's name in messages, e.g. "timed run 2"
///
/// The replays run in other processes than the counted run, so an object must have the same id
/// in every process: the probe's object handle must be integral (the renderer's own index, or an
/// id table it fills in a deterministic order), never an address.
///
/// Times are the process's CPU time (every thread's) over the build and over the render, wall
/// time beside them; the recording is read before the render and written after it, and the
/// batch re-timing runs after it, so none of them is in TR or TR_MIN. Errors (a bad
/// environment, a divergent replay, an unreadable recording) never leave process_run: the first
/// is kept, the probe goes off, and the report carries it for the command to name the run.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "../probe/census.hpp"
#include "../probe/clock.hpp"
#include "../probe/counters.hpp"
#include "../probe/error.hpp"
#include "../probe/probe.hpp"
#include "../probe/recording.hpp"
#include "../probe/timer.hpp"
#include "number.hpp"
#include "recording_file.hpp"

namespace rayprobe {

/// The first line of a process report (and its version).
inline constexpr const char* process_report_magic = "rayprobe-process-report 1";

/// A run's phase as the environment names it.
enum class process_phase : std::uint8_t {
  none,            ///< not measured (no RAYPROBE_PHASE)
  count,           ///< counted run, records
  time,            ///< timed run, hooks inactive
  replay,          ///< checked replay: fingerprints compared, tests kept and re-timed (batch)
  replay_plain,    ///< nothing but the recorded objects' tests (TR_MIN)
  replay_per_call  ///< each test between two cycle-counter reads (the per-call estimator)
};

/// The phase's word in RAYPROBE_PHASE.
inline const char* name(process_phase p) {
  constexpr const char* names[] = {"none",   "count",        "time",
                                   "replay", "replay-plain", "replay-per-call"};
  return names[static_cast<std::size_t>(p) % 6];
}

/// A run's settings, from the environment.
struct process_settings {
  process_phase phase = process_phase::none;
  std::string report;     ///< RAYPROBE_REPORT
  std::string recording;  ///< RAYPROBE_RECORDING
  std::string run;        ///< RAYPROBE_RUN
  unsigned threads = 1;   ///< RAYPROBE_THREADS
};

/// Reads the settings from the environment; usage_error naming the variable when one is wrong.
inline process_settings process_settings_from_env() {
  auto env = [](const char* k) {
    const char* v = std::getenv(k);
    return std::string(v ? v : "");
  };
  process_settings s;
  const std::string ph = env("RAYPROBE_PHASE");
  if (ph.empty()) return s;
  bool known = false;
  for (process_phase p : {process_phase::count, process_phase::time, process_phase::replay,
                          process_phase::replay_plain, process_phase::replay_per_call})
    if (ph == name(p)) {
      s.phase = p;
      known = true;
    }
  if (!known)
    RAYPROBE_THROW(
        usage_error("rayprobe.process",
                    "RAYPROBE_PHASE is '" + ph +
                        "' (expected count, time, replay, replay-plain or replay-per-call)"));
  s.report = env("RAYPROBE_REPORT");
  s.recording = env("RAYPROBE_RECORDING");
  s.run = env("RAYPROBE_RUN");
  if (s.run.empty()) s.run = ph + " run";
  if (s.report.empty())
    RAYPROBE_THROW(usage_error("rayprobe.process",
                               "RAYPROBE_PHASE=" + ph + " needs RAYPROBE_REPORT (a file path)"));
  if (s.phase != process_phase::time && s.recording.empty())
    RAYPROBE_THROW(usage_error("rayprobe.process",
                               "RAYPROBE_PHASE=" + ph + " needs RAYPROBE_RECORDING (a file path)"));
  const std::string t = env("RAYPROBE_THREADS");
  if (!t.empty()) {
    char* end = nullptr;
    const long v = std::strtol(t.c_str(), &end, 10);
    if (*end || v < 1 || v > 1024)
      RAYPROBE_THROW(
          usage_error("rayprobe.process", "RAYPROBE_THREADS is '" + t + "' (expected 1 to 1024)"));
    s.threads = static_cast<unsigned>(v);
  }
  return s;
}

namespace detail {
/// One line of a report's value: line breaks become spaces.
inline std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}
}  // namespace detail

/// One run of a renderer process through its probe (see the file comment).
template <class Probe>
class process_run {
 public:
  /// Reads the phase from the environment; `info` names the recording's scene and testing
  /// procedure (a replay of a recording of another scene or TP is refused).
  explicit process_run(Probe& p, recording_info info = {}) : p_(p), info_(std::move(info)) {
#if RAYPROBE_HAS_EXCEPTIONS
    try {
      s_ = process_settings_from_env();
    } catch (const std::exception& e) {
      s_.phase = process_phase::none;
      fail(e.what());
      // A bad environment under `rayprobe measure` is reported where it expects the report.
      if (const char* r = std::getenv("RAYPROBE_REPORT")) s_.report = r;
    }
#else
    s_ = process_settings_from_env();
#endif
  }
  /// Takes the phase from `s` instead of the environment.
  process_run(Probe& p, recording_info info, process_settings s)
      : p_(p), info_(std::move(info)), s_(std::move(s)) {}
  process_run(const process_run&) = delete;
  process_run& operator=(const process_run&) = delete;
  /// Writes the report if finish() was not called (a renderer that returns from main early).
  ~process_run() {
    if (!finished_) finish();
  }

  /// Whether this process is a run of `rayprobe measure`.
  bool active() const { return s_.phase != process_phase::none; }
  /// The run's settings.
  const process_settings& settings() const { return s_; }
  /// The first error met, or empty.
  const std::string& error() const { return error_; }

  /// Runs the build `f` with the hooks off and takes TB (process CPU time); returns what f does.
  template <class F>
  decltype(auto) build(F&& f) {
    struct restore {
      ~restore() { set_hooks_active(true); }
    } on;
    set_hooks_active(false);
    const stopwatch<process_cpu_clock> cpu;
    struct take {  // TB also when f returns a value
      process_run& r;
      const stopwatch<process_cpu_clock>& c;
      ~take() { r.TB_ = c.seconds(); }
    } t{*this, cpu};
    return f();
  }
  /// TB measured by the renderer itself (a build that ends in a hook), in seconds of CPU time.
  void set_build_seconds(double s) { TB_ = s; }
  /// The census of the structure (the S subset).
  void set_census(const census& c) { census_ = c; }
  /// N, the scene's objects.
  void set_objects(std::uint64_t n) { objects_ = n; }
  /// The hash of what the render made, when known only after end() (e.g. of the image file).
  void set_output_hash(std::uint64_t h) { hash_ = h; }
  /// Whether the queries a checked replay keeps can be tested again after the render (the batch
  /// estimator, C_fail): false when the probe's queries point into the render's own state.
  void set_retimable(bool on) { retimable_ = on; }
  /// The row's names (the command may override them).
  void set_names(std::string scene, std::string rsa) {
    scene_ = std::move(scene);
    rsa_ = std::move(rsa);
  }
  /// The recording's scene and testing procedure, when known only after construction (before
  /// begin()).
  void set_info(recording_info info) { info_ = std::move(info); }
  /// A count of the renderer's own for the report (e.g. queries a cache answered), by name.
  void set_event(const std::string& name, std::uint64_t v) { events_.emplace_back(name, v); }
  /// Keeps an error found by the renderer's side of the instrumentation (the report carries it).
  void fail(const std::string& what) {
    if (error_.empty()) error_ = detail::one_line(what);
  }

  /// Starts the phase's run of the probe (the render's start); in a replay, reads the recording
  /// first.
  void begin() {
    if (!active() || begun_ || !error_.empty()) return;
    begun_ = true;
#if RAYPROBE_HAS_EXCEPTIONS
    try {
#endif
      switch (s_.phase) {
        case process_phase::count:
          p_.begin_count(info_);
          break;
        case process_phase::time:
          p_.begin_time();
          break;
        default: {
          recording rec = read_recording(s_.recording, info_);
          (void)cycle_pair_ticks();  // calibrated before the render
          p_.begin_replay(s_.phase == process_phase::replay         ? replay_kind::checked
                          : s_.phase == process_phase::replay_plain ? replay_kind::plain
                                                                    : replay_kind::per_call,
                          std::move(rec));
        }
      }
#if RAYPROBE_HAS_EXCEPTIONS
    } catch (const std::exception& e) {
      fail(e.what());
      return;
    }
#endif
    window_.emplace();
    wall_.restart();
    cpu_.restart();
    open_ = true;
  }
  /// Ends the phase's run (the render's end): takes TR and ends the probe's run. `output_hash`: a
  /// hash of what the render made (e.g. of the image), which must be the same in every run (0:
  /// none).
  void end(std::uint64_t output_hash = 0) {
    if (!open_) return;
    open_ = false;
    TR_ = cpu_.seconds();
    wall_seconds_ = wall_.seconds();
    hash_ = output_hash;
#if RAYPROBE_HAS_EXCEPTIONS
    try {
#endif
      run_ = p_.end();
#if RAYPROBE_HAS_EXCEPTIONS
    } catch (const std::exception& e) {
      fail(e.what());
    }
#endif
    counted_ = window_->elapsed();
  }
  /// begin(), the render `f` (returning its output hash, or void), end(hash); returns f's value.
  template <class F>
  decltype(auto) render(F&& f) {
    begin();
    if constexpr (std::is_void_v<std::invoke_result_t<F&>>) {
      f();
      end();
    } else {
      decltype(auto) r = f();
      end(static_cast<std::uint64_t>(r));
      return r;
    }
  }

  /// Writes the report (once): in the counted run also the recording, in a checked replay the
  /// batch re-timing. Returns false when this run failed or the report could not be written
  /// (then the reason is on stderr); true for an inert run.
  bool finish() {
    if (finished_) return error_.empty();
    finished_ = true;
    if (open_) end();
    if (s_.report.empty()) {
      if (!error_.empty()) std::fprintf(stderr, "rayprobe: %s\n", error_.c_str());
      return error_.empty();
    }
    if (!begun_ && error_.empty() && active())
      fail("the renderer never began its render (process_run::begin)");
    std::vector<std::pair<std::string, std::string>> kv;
    auto put = [&](const std::string& k, const std::string& v) { kv.emplace_back(k, v); };
#if RAYPROBE_HAS_EXCEPTIONS
    try {
#endif
      if (error_.empty() && s_.phase == process_phase::count) {
        const recording* rec = p_.recorded();
        if (!rec)
          fail("the counted run recorded nothing");
        else {
          write_recording(*rec, s_.recording);
          put("recorded", std::to_string(rec->queries()));
          put("recording_digest", rayprobe::number::hex64(rec->digest()));
        }
      }
      if (error_.empty() && s_.phase == process_phase::replay && retimable_) {
        put("tmin_batch", rayprobe::number::shortest(p_.retime(s_.threads)));
        put("batch_threads", std::to_string(s_.threads));
        put("c_fail", rayprobe::number::shortest(p_.failing_test_seconds()));
      }
      if (error_.empty() && s_.phase == process_phase::replay_per_call) {
        put("tmin_per_call", rayprobe::number::shortest(p_.per_call_seconds()));
      }
#if RAYPROBE_HAS_EXCEPTIONS
    } catch (const std::exception& e) {
      fail(e.what());
    }
#endif
    std::ostringstream out;
    out << process_report_magic << '\n';
    out << "run " << detail::one_line(s_.run) << '\n';
    out << "phase " << name(s_.phase) << '\n';
    if (!scene_.empty()) out << "scene " << detail::one_line(scene_) << '\n';
    if (!rsa_.empty()) out << "rsa " << detail::one_line(rsa_) << '\n';
    out << "objects " << objects_ << '\n';
    if (TB_ >= 0) out << "TB " << rayprobe::number::shortest(TB_) << '\n';
    if (TR_ >= 0) out << "TR " << rayprobe::number::shortest(TR_) << '\n';
    if (wall_seconds_ >= 0) out << "wall " << rayprobe::number::shortest(wall_seconds_) << '\n';
    out << "output_hash " << rayprobe::number::hex64(hash_) << '\n';
    out << "threads " << run_.threads << '\n';
    out << "replayed " << run_.replayed << '\n';
    for (auto k : all_query_kinds)
      out << "query " << name(k) << ' ' << run_.invariants.issued(k) << ' '
          << run_.invariants.hits(k) << '\n';
    for (std::size_t i = 0; i < counter_count; ++i)
      out << "count " << name(static_cast<counter>(i)) << ' ' << counted_.values()[i] << '\n';
    if (census_)
      out << "census " << census_->NG << ' ' << census_->NE << ' ' << census_->NEE << ' '
          << census_->NER << '\n';
    for (const auto& [k, v] : events_) out << "event " << detail::one_line(k) << ' ' << v << '\n';
    for (const auto& [k, v] : kv) out << k << ' ' << v << '\n';
    if (!error_.empty()) out << "error " << error_ << '\n';
    out << "end\n";
    const std::string tmp = s_.report + ".part";
    {
      std::ofstream f(tmp, std::ios::trunc);
      f << out.str();
      f.close();
      if (!f || std::rename(tmp.c_str(), s_.report.c_str()) != 0) {
        std::remove(tmp.c_str());
        std::fprintf(stderr, "rayprobe: cannot write the report %s\n", s_.report.c_str());
        return false;
      }
    }
    if (!error_.empty()) std::fprintf(stderr, "rayprobe: %s: %s\n", s_.run.c_str(), error_.c_str());
    return error_.empty();
  }

 private:
  Probe& p_;
  recording_info info_;
  process_settings s_;
  std::string error_, scene_, rsa_;
  std::optional<census> census_;
  std::uint64_t objects_ = 0, hash_ = 0;
  double TB_ = -1, TR_ = -1, wall_seconds_ = -1;
  bool begun_ = false, open_ = false, finished_ = false, retimable_ = true;
  std::optional<counts_since> window_;
  stopwatch<steady_clock> wall_;
  stopwatch<process_cpu_clock> cpu_;
  probe_run run_;
  counts counted_;
  std::vector<std::pair<std::string, std::uint64_t>> events_;
};

namespace detail {
/// Adds counts another process made to this thread's counters, so a driver's counter windows
/// (the protocol's checks) see a run of another process as they see one of their own.
inline void add_counts(const counts& c) {
  thread_block& b = this_thread_block();
  for (std::size_t i = 0; i < counter_count; ++i) b.add(static_cast<counter>(i), c.values()[i]);
}
}  // namespace detail

}  // namespace rayprobe
