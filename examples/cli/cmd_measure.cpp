// `rayprobe measure [options] -- CMD ARGS…`: the experiment protocol over a renderer whose render
// is a whole process. Each run of the protocol is one process of CMD with its phase in the
// environment (include/rayprobe/method/process.hpp): the counted run (S, D, the recording), a
// checked replay, a warm-up, then interleaved timed runs and replays. Every run is checked against
// the counted one (queries by kind, output hash, what it counted), and the row is printed with the
// same tables and files as `rayprobe run`.

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#if defined(__unix__) || defined(__APPLE__)
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#define RAYPROBE_CLI_HAVE_FORK 1
#endif

#include <rayprobe/method/machine.hpp>
#include <rayprobe/method/measure.hpp>
#include <rayprobe/method/process.hpp>
#include <rayprobe/method/protocol.hpp>
#include <rayprobe/method/report.hpp>
#include <rayprobe/method/settings.hpp>
#include <rayprobe/probe/clock.hpp>
#include <rayprobe/probe/timer.hpp>

#include "atomic_output.hpp"
#include "commands.hpp"
#include "options.hpp"

namespace rayprobe::cli {

namespace {

/// A run's report as read back: its lines by key, and the parsed figures.
struct run_report {
  std::string name;  ///< the run, e.g. "timed run 2"
  std::map<std::string, std::string> kv;
  counts invariants;  ///< queries issued and hit by kind, as the probe saw them
  counts counted;     ///< what the run's hooks counted
  std::optional<census> cs;
  std::uint64_t hash = 0;

  bool has(const std::string& k) const { return kv.count(k) != 0; }
  double number(const std::string& k) const { return std::stod(kv.at(k)); }
  std::uint64_t whole(const std::string& k) const { return std::stoull(kv.at(k)); }
};

std::string tail_of(const std::string& path, std::size_t lines) {
  std::ifstream f(path);
  std::vector<std::string> all;
  std::string l;
  while (std::getline(f, l)) all.push_back(l);
  std::string s;
  for (std::size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i)
    s += "\n    | " + all[i];
  return s;
}

/// Reads a report; format_error naming the file and line when it is not one.
run_report read_report(const std::string& path, const std::string& run) {
  std::ifstream f(path);
  if (!f) RAYPROBE_THROW(io_error("rayprobe.measure", "cannot read " + path));
  run_report r;
  r.name = run;
  std::string line;
  int n = 0;
  bool ended = false;
  auto bad = [&](const std::string& what) {
    RAYPROBE_THROW(format_error("rayprobe.measure", path + ":" + std::to_string(n) + ": " + what));
  };
  while (std::getline(f, line)) {
    ++n;
    if (n == 1) {
      if (line != process_report_magic) bad(std::string("expected '") + process_report_magic + "'");
      continue;
    }
    if (line == "end") {
      ended = true;
      break;
    }
    const auto sp = line.find(' ');
    if (sp == std::string::npos) bad("expected 'key value', found '" + line + "'");
    const std::string k = line.substr(0, sp), v = line.substr(sp + 1);
    std::istringstream in(v);
    if (k == "query") {
      std::string kind;
      std::uint64_t issued = 0, hits = 0;
      if (!(in >> kind >> issued >> hits)) bad("expected 'query KIND ISSUED HITS'");
      bool known = false;
      for (auto q : all_query_kinds)
        if (kind == name(q)) {
          r.invariants[issued_counter(q)] = issued;
          r.invariants[hit_counter(q)] = hits;
          known = true;
        }
      if (!known) bad("unknown query kind '" + kind + "'");
    } else if (k == "count") {
      std::string c;
      std::uint64_t value = 0;
      if (!(in >> c >> value)) bad("expected 'count COUNTER VALUE'");
      bool known = false;
      for (std::size_t i = 0; i < counter_count; ++i)
        if (c == name(static_cast<counter>(i))) {
          r.counted[static_cast<counter>(i)] = value;
          known = true;
        }
      if (!known) bad("unknown counter '" + c + "'");
    } else if (k == "census") {
      census x;
      if (!(in >> x.NG >> x.NE >> x.NEE >> x.NER)) bad("expected 'census NG NE NEE NER'");
      r.cs = x;
    } else if (k == "event") {
      r.kv["event " + v.substr(0, v.rfind(' '))] = v.substr(v.rfind(' ') + 1);
    } else {
      r.kv[k] = v;
    }
  }
  if (!ended) bad("the report ends before its 'end' line (cut short)");
  try {
    if (r.has("output_hash")) r.hash = std::stoull(r.kv["output_hash"], nullptr, 16);
    for (const char* k : {"TB", "TR", "wall", "tmin_batch", "c_fail", "tmin_per_call"})
      if (r.has(k)) (void)r.number(k);
  } catch (const std::exception&) {
    RAYPROBE_THROW(format_error("rayprobe.measure", path + ": a number that does not read as one"));
  }
  return r;
}

/// A directory of the runs' files, removed at the end unless kept.
class work_dir {
 public:
  explicit work_dir(const std::string& keep) : keep_(!keep.empty()) {
    if (keep_) {
      path_ = keep;
      std::error_code ec;
      std::filesystem::create_directories(path_, ec);
      if (ec)
        RAYPROBE_THROW(
            io_error("rayprobe.measure", "cannot create " + path_ + ": " + ec.message()));
      return;
    }
#if RAYPROBE_CLI_HAVE_FORK
    std::string t = (std::filesystem::temp_directory_path() / "rayprobe-measure-XXXXXX").string();
    if (!mkdtemp(t.data()))
      RAYPROBE_THROW(io_error("rayprobe.measure", "cannot create a temporary directory " + t));
    path_ = t;
#endif
  }
  ~work_dir() {
    if (keep_ || path_.empty()) return;
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  work_dir(const work_dir&) = delete;
  work_dir& operator=(const work_dir&) = delete;
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  bool keep_;
  std::string path_;
};

std::string file_name_of(const std::string& run) {
  std::string s;
  for (char c : run) s += (c == ' ' || c == '(' || c == ')' || c == '/') ? '_' : c;
  return s;
}

std::string shell_words(const std::vector<std::string>& cmd) {
  std::string s;
  for (const std::string& a : cmd) {
    const bool plain = !a.empty() && a.find_first_of(" \t'\"\\$`*?;&|<>()") == std::string::npos;
    s += (s.empty() ? "" : " ") + (plain ? a : "'" + a + "'");
  }
  return s;
}

#if RAYPROBE_CLI_HAVE_FORK
// SIGINT, SIGTERM or SIGHUP during a measurement: the running process is sent the signal too;
// when it has ended, the measurement stops (interrupted is thrown), its temporary directory is
// removed, and the program ends by the same signal.
volatile std::sig_atomic_t g_stop = 0;
volatile pid_t g_child = 0;

extern "C" void stop_measuring(int sig) {
  g_stop = sig;
  if (g_child > 0) kill(g_child, sig);
}

void catch_stop_signals() {
  std::signal(SIGINT, stop_measuring);
  std::signal(SIGTERM, stop_measuring);
  std::signal(SIGHUP, stop_measuring);
}
#endif

/// The measurement was stopped by signal `sig`.
struct interrupted {
  int sig;
};

/// Runs the renderer's processes (see the file comment).
class runner {
 public:
  runner(std::vector<std::string> cmd, const work_dir& dir, bool show_output, int cpu)
      : cmd_(std::move(cmd)), dir_(dir), show_(show_output), cpu_(cpu) {}

  /// One run of the command in phase `ph`; its report, checked to be complete and error-free.
  run_report run(const std::string& name, process_phase ph, unsigned threads) {
    const std::string stem = file_name_of(name);
    const std::string report = dir_.file(stem + ".report"), log = dir_.file(stem + ".log");
    std::fprintf(stderr, "rayprobe measure: %s ...", name.c_str());
    std::fflush(stderr);
    const stopwatch<steady_clock> w;
#if RAYPROBE_CLI_HAVE_FORK
    if (g_stop) throw interrupted{g_stop};
    const pid_t pid = fork();
    if (pid < 0)
      RAYPROBE_THROW(io_error("rayprobe.measure",
                              std::string("cannot start a process: ") + std::strerror(errno)));
    if (pid == 0) {
      setenv("RAYPROBE_PHASE", rayprobe::name(ph), 1);
      setenv("RAYPROBE_REPORT", report.c_str(), 1);
      setenv("RAYPROBE_RECORDING", recording().c_str(), 1);
      setenv("RAYPROBE_THREADS", std::to_string(threads).c_str(), 1);
      setenv("RAYPROBE_RUN", name.c_str(), 1);
#if defined(__linux__)
      if (cpu_ >=
          0) {  // every process of the measurement on one CPU: the cores may differ in speed
        cpu_set_t set;
        CPU_ZERO(&set);
        CPU_SET(cpu_, &set);
        (void)sched_setaffinity(0, sizeof set, &set);
      }
#endif
      const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, 1);
        if (!show_) dup2(fd, 2);
        close(fd);
      }
      std::vector<char*> argv;
      for (const std::string& a : cmd_) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execvp(argv[0], argv.data());
      std::fprintf(stderr, "rayprobe measure: cannot run %s: %s\n", cmd_[0].c_str(),
                   std::strerror(errno));
      _exit(127);
    }
    g_child = pid;
    if (g_stop) kill(pid, g_stop);  // the signal came between the fork and the line above
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    g_child = 0;
    if (g_stop) {
      std::fprintf(stderr, " stopped by signal %d\n", static_cast<int>(g_stop));
      throw interrupted{g_stop};
    }
    std::fprintf(stderr, " %.2f s\n", w.seconds());
    std::optional<run_report> r;
    if (std::filesystem::exists(report)) r = read_report(report, name);
    auto fail = [&](const std::string& what) -> run_report {
      RAYPROBE_THROW(divergence_error(
          "rayprobe.measure",
          name + " (" + shell_words(cmd_) + ", RAYPROBE_PHASE=" + rayprobe::name(ph) + "): " +
              what + (show_ ? std::string() : "; its output (" + log + "):" + tail_of(log, 12))));
    };
    if (r && r->has("error")) return fail(r->kv["error"]);
    if (WIFSIGNALED(status))
      return fail(std::string("killed by signal ") + std::to_string(WTERMSIG(status)) + " (" +
                  strsignal(WTERMSIG(status)) + ")");
    if (WIFEXITED(status) && WEXITSTATUS(status) != 0)
      return fail("exited with status " + std::to_string(WEXITSTATUS(status)));
    if (!r)
      return fail(
          "wrote no report (RAYPROBE_REPORT): is it instrumented with rayprobe::process_run, with "
          "its probe "
          "at the query site, and does it reach finish()?");
    if (r->kv["phase"] != rayprobe::name(ph))
      return fail("its report is of phase '" + r->kv["phase"] + "', not '" + rayprobe::name(ph) +
                  "'");
    return *r;
#else
    (void)ph;
    (void)threads;
    RAYPROBE_THROW(usage_error("rayprobe.measure",
                               "measuring a renderer process needs a POSIX system (fork, exec)"));
#endif
  }

  std::string recording() const { return dir_.file("recording.rprec"); }
  const std::vector<std::string>& command() const { return cmd_; }

 private:
  std::vector<std::string> cmd_;
  const work_dir& dir_;
  bool show_;
  int cpu_;
};

/// The CPU of --cpu: the one this program runs on (start), -1 (none, or where the platform
/// cannot pin), or the number given.
int cpu_of(const cpu_choice& c) {
  if (c.how == cpu_choice::kind::none) return -1;
#if defined(__linux__)
  if (c.how == cpu_choice::kind::start) return sched_getcpu();
  cpu_set_t set;
  if (c.number >= CPU_SETSIZE || sched_getaffinity(0, sizeof set, &set) != 0 ||
      !CPU_ISSET(c.number, &set))
    throw command_line_error("cannot run on CPU " + std::to_string(c.number) +
                             " (not one of this process's)");
  return c.number;
#else
  if (c.how != cpu_choice::kind::start)
    throw command_line_error("--cpu: this platform cannot pin processes");
  return -1;
#endif
}

/// The options of `rayprobe measure`.
struct measure_options {
  repeat_options repeats{3, 1};
  tmin_estimator estimator = tmin_estimator::batch;
  t_it_estimator tit = t_it_estimator::cost_model;
  int threads = 0;
  std::string scene, rsa, tp, keep;
  output_options out;
  cpu_choice cpu;
  bool show_output = false;
  std::vector<std::string> cmd;
};

/// One measurement of the renderer's processes: the runs of the protocol, each checked against
/// the counted one (see the file comment).
class process_measurement {
 public:
  process_measurement(const measure_options& o, runner& r)
      : o_(o),
        r_(r),
        batch_(o.estimator == tmin_estimator::batch),
        retime_threads_(static_cast<unsigned>(o.threads)) {}

  /// The protocol's observations of the renderer, with what its counted run reported.
  observations observe_renderer() {
    experiment e;
    e.expect_counts = true;
    e.TB_estimator = "process-cpu";
    e.TR_estimator = "process-cpu";
    e.TMIN_estimator = name(o_.estimator);
    e.counted_run = [this] { return counted_run(); };
    e.timed_run = [this] { return timed_run(); };
    e.replay_run = [this] { return replay_run(); };
    if (o_.tit == t_it_estimator::cost_model) {
      e.t_it_model = [this](const counts& c, double tmin) {
        return c_fail_ > 0 ? t_it_cost_model(c, tmin, replayed_, c_fail_) : -1.0;
      };
      e.T_IT_estimator = "cost model: N_succ*C_succ + N_fail*C_fail";
    } else {
      e.notes.push_back("T_IT not measured (--tit-estimator none): YRAT undefined");
    }
    protocol_settings ps;
    ps.repeats = o_.repeats.repeats;
    ps.warmup = o_.repeats.warmup;
    ps.max_cv = o_.repeats.max_cv;
    ps.summary = o_.repeats.summary;
    ps.progress = [this](const char* phase, int i, int) {
      const std::string p = phase;
      if (p == "warm-up")
        which_ = "warm-up timed run " + std::to_string(i + 1);
      else if (p == "timed")
        which_ = "timed run " + std::to_string(i + 1);
      else if (p == "replay")
        which_ = "replay " + std::to_string(i + 1);
    };
    observations ob = observe(e, ps);
    complete(ob);
    return ob;
  }

 private:
  void against_counted(const run_report& x) const {
    if (!rayprobe::detail::same_invariants(x.invariants, counted_->invariants))
      RAYPROBE_THROW(divergence_error(
          "rayprobe.measure",
          x.name + " issued " + rayprobe::detail::invariants_text(x.invariants) +
              ", the counted run " + rayprobe::detail::invariants_text(counted_->invariants) +
              ": the renderer's queries differ between its processes"));
    if (x.hash != counted_->hash)
      rayprobe::detail::different_output(x.name, x.hash, counted_->hash);
    rayprobe::detail::add_counts(x.counted);  // the protocol's windows see what the run counted
  }

  // The counted run, then the checked replay: it must count nothing, and give what the estimator
  // needs.
  counts counted_run() {
    counted_ = r_.run("counted run", process_phase::count, 1);
    if (retime_threads_ == 0)
      retime_threads_ = std::max<unsigned>(1, static_cast<unsigned>(counted_->whole("threads")));
    rayprobe::detail::add_counts(counted_->counted);
    run_report checked = r_.run("checked replay", process_phase::replay, retime_threads_);
    counts none;
    std::swap(none, checked.counted);  // checked below like every replay: nothing counted
    against_counted(checked);
    const std::string c = rayprobe::detail::counted_in(none);
    if (!c.empty())
      RAYPROBE_THROW(usage_error("rayprobe.measure",
                                 "the checked replay counted " + c +
                                     ": a replay must count nothing (a hook that ignores the "
                                     "run-time switch)"));
    replayed_ = checked.whole("replayed");
    if (checked.has("c_fail")) c_fail_ = checked.number("c_fail");
    if (batch_ && !checked.has("tmin_batch"))
      RAYPROBE_THROW(usage_error(
          "rayprobe.measure",
          "the checked replay reported no batch re-timing: the renderer's queries cannot be "
          "tested again after its render (process_run::set_retimable(false)); use "
          "--estimator per-call"));
    return counted_->invariants;
  }

  timed_times timed_run() {
    const run_report t = r_.run(which_, process_phase::time, 1);
    against_counted(t);
    timed_times x;
    if (!t.has("TR"))
      RAYPROBE_THROW(format_error("rayprobe.measure",
                                  which_ + "'s report has no TR (the render never ended?)"));
    x.TR = t.number("TR");
    if (t.has("wall")) x.wall = t.number("wall");
    if (t.has("TB") && which_.rfind("warm-up", 0) != 0) TB_.push_back(t.number("TB"));
    // The warm-up's replay follows its timed run without a progress call of its own.
    if (which_.rfind("warm-up timed run ", 0) == 0) which_ = "warm-up replay " + which_.substr(18);
    return x;
  }

  replay_times replay_run() {
    replay_times x;
    const run_report p = r_.run(
        which_, batch_ ? process_phase::replay : process_phase::replay_plain, retime_threads_);
    against_counted(p);
    x.TR_MIN = p.number("TR");
    x.invariants = p.invariants;
    if (batch_) {
      if (!p.has("tmin_batch"))
        RAYPROBE_THROW(
            format_error("rayprobe.measure", which_ + "'s report has no batch re-timing"));
      x.TMIN_RSA = p.number("tmin_batch");
    } else {
      const run_report c =
          r_.run(which_ + " (per-call timers)", process_phase::replay_per_call, retime_threads_);
      against_counted(c);
      if (!c.has("tmin_per_call"))
        RAYPROBE_THROW(format_error("rayprobe.measure", c.name + "'s report has no per-call time"));
      x.TMIN_RSA = c.number("tmin_per_call");
    }
    return x;
  }

  // What the counted run's report says beyond the protocol's figures.
  void complete(observations& ob) {
    ob.census = counted_->cs;
    if (!ob.census) ob.census_reason = "the renderer's report gave no census of its data structure";
    ob.scene = !o_.scene.empty()        ? o_.scene
               : counted_->has("scene") ? counted_->kv["scene"]
                                        : "scene";
    ob.rsa = !o_.rsa.empty() ? o_.rsa : counted_->has("rsa") ? counted_->kv["rsa"] : "rsa";
    ob.objects = counted_->whole("objects");
    ob.TB = TB_;
    if (TB_.empty()) ob.notes.push_back("TB not measured: the renderer reported no build time");
    if (o_.tit == t_it_estimator::cost_model && c_fail_ <= 0)
      ob.T_IT_reason =
          "the T_IT cost model needs C_fail, which the renderer's checked replay did not measure "
          "(its "
          "queries cannot be tested again after the render)";
    for (const auto& [k, v] : counted_->kv)
      if (k.rfind("event ", 0) == 0) ob.events[k.substr(6)] = std::stoull(v);
    ob.notes.push_back("each run a process of its own; batch re-timing on " +
                       std::to_string(retime_threads_) + " thread(s)");
  }

  const measure_options& o_;
  runner& r_;
  bool batch_;
  unsigned retime_threads_;
  std::optional<run_report> counted_;
  std::vector<double> TB_;
  std::string which_;  // the next run's name, from the protocol's progress
  double c_fail_ = -1;
  std::uint64_t replayed_ = 0;
};

/// The row's table with the settings lines of the measurement.
result_table measurement_table(const measure_options& o, int cpu, const minimum_test_output& row) {
  const int repeats = o.repeats.repeats;
  const std::string cmd = shell_words(o.cmd);
  result_table t;
  t.title = "Minimum test output: " + row.rsa;
  t.settings = {
      {"testing procedure", o.tp.empty() ? cmd : o.tp},
      {"command", cmd},
      {"repeats", std::to_string(repeats) + " timed runs and " + std::to_string(repeats) +
                      " replays after " + std::to_string(o.repeats.warmup) +
                      " of each discarded (warm-up), each a process of its own; " +
                      (o.repeats.summary == repeat_summary::fastest
                           ? "each time its fastest repeat"
                           : "each figure the median of its repeats")},
      {"time base",
       "work: the renderer process's CPU time (all its threads) over its build (TB) and its render "
       "(TR, "
       "TR_MIN); the batch re-timing's CPU time summed over its threads; TR_wall (JSON, CSV) the "
       "timed "
       "runs' wall time"},
      {"TMIN_RSA",
       o.estimator == tmin_estimator::batch
           ? "batch (each replay is checked: fingerprints compared and its tests kept, then "
             "re-timed in "
             "tight loops after its render, fastest of three passes; TR_MIN includes the check)"
           : "per-call (a replay of its own with a cycle-counter pair around each test, the pair's "
             "cost "
             "subtracted; TR_MIN from a plain replay)"},
      {"T_IT (YRAT)",
       o.tit == t_it_estimator::cost_model
           ? "cost model: N_succ*C_succ + N_fail*C_fail (C_fail: the checked replay's "
             "queries against other objects)"
           : "not measured"},
      {"CPU", cpu >= 0 ? "every run on CPU " + std::to_string(cpu) + " (cores may differ in speed)"
                       : "not pinned (the scheduler places every process)"},
      {"machine", rayprobe::machine_text()},
  };
  t.rows.push_back(row);
  return t;
}

int measure_in_dir(const measure_options& o, int cpu) {
  work_dir dir(o.keep);
  runner r(o.cmd, dir, o.show_output, cpu);
  const stopwatch<steady_clock> total;
  const minimum_test_output row = compute(process_measurement(o, r).observe_renderer());
  const bool batch = o.estimator == tmin_estimator::batch;
  std::fprintf(stderr, "rayprobe measure: %d runs in %.1f s\n",
               2 + (o.repeats.warmup + o.repeats.repeats) * (batch ? 2 : 3), total.seconds());
  const result_table t = measurement_table(o, cpu, row);
  render(std::cout, t, o.out.format);
  write_outputs(o.out, [&](std::ostream& out, output_format f) { render(out, t, f); });
  return 0;
}

int run_measure(const measure_options& o) {
  if (o.cmd.empty()) throw command_line_error("no command to measure: give it after '--'");
  const int cpu = cpu_of(o.cpu);
#if RAYPROBE_CLI_HAVE_FORK
  catch_stop_signals();
#endif
  try {
    return measure_in_dir(o, cpu);
  } catch (const interrupted& i) {  // the work directory is gone; end as the signal would
    std::signal(i.sig, SIG_DFL);
    std::raise(i.sig);
    return 128 + i.sig;
  }
}

}  // namespace

command add_measure(CLI::App& program) {
  auto o = std::make_shared<measure_options>();
  CLI::App* c =
      add_command(program, "measure",
                  "measure a renderer process instrumented with the probe: rayprobe measure "
                  "[options] -- CMD ARGS...",
                  "rayprobe measure [--repeats K] [--warmup W] [--estimator batch|per-call] "
                  "[--tit-estimator cost-model|none]\n"
                  "                 [--summary median|fastest] [--max-cv CV] [--threads N] "
                  "[--scene NAME] [--rsa NAME] [--tp TEXT]\n"
                  "                 [--json FILE] [--csv FILE] [--markdown FILE] [--latex FILE] "
                  "[--format FMT] [--keep DIR]\n"
                  "                 [--cpu start|none|N] [--show-output] -- CMD ARGS...",
                  "Measures a renderer whose render is a whole process, instrumented with "
                  "rayprobe's probe and\n"
                  "rayprobe::process_run (include/rayprobe/method/process.hpp): runs CMD once per "
                  "run of the protocol, its\n"
                  "phase in the environment (RAYPROBE_PHASE and the rest) — the counted run (S, D, "
                  "the recording),\n"
                  "a checked replay, W warm-up runs, then K timed runs (TR) interleaved with K "
                  "replays of the ideal\n"
                  "RSA (TR_MIN, TMIN_RSA) — checks every run against the counted one (queries by "
                  "kind, output hash,\n"
                  "nothing counted in a timed run or a replay), and prints the minimum test output "
                  "as `rayprobe run`\n"
                  "does. A run that fails, diverges or writes no report stops the measurement with "
                  "an error naming it.\n"
                  "The runs' reports, logs and recording go to a temporary directory, removed at "
                  "the end (--keep DIR\n"
                  "keeps them), and also when SIGINT, SIGTERM or SIGHUP stops the measurement (the "
                  "running process\n"
                  "is sent the signal too). Times are the process's CPU time over the build and "
                  "the render.");
  add_repeat_options(*c, o->repeats);
  add_choice(*c, "-e,--estimator", o->estimator, parse_tmin_estimator, tmin_estimator_names(), "E",
             "TMIN_RSA estimator: batch (default: each checked replay's tests re-timed in CPU time "
             "after its render) "
             "or per-call (a replay of its own with a cycle-counter pair around each test)");
  add_choice(*c, "--tit-estimator", o->tit, parse_t_it_estimator, {"cost-model", "none"}, "E",
             "T_IT estimator: cost-model (default: N_succ*C_succ + N_fail*C_fail, C_fail from the "
             "checked replay) "
             "or none");
  c->add_option(
       "-j,--threads", o->threads,
       "threads of the batch re-timing (default 0: as many as made queries in the counted run)")
      ->type_name("N")
      ->check(CLI::Range(0, 1024));
  c->add_option("--scene", o->scene, "the row's scene (default: the renderer's)")
      ->type_name("NAME");
  c->add_option("--rsa", o->rsa, "the row's RSA (default: the renderer's)")->type_name("NAME");
  c->add_option("--tp", o->tp, "the testing procedure in the settings lines (default: the command)")
      ->type_name("TEXT");
  add_output_options(*c, o->out, "the row");
  add_cpu_option(*c, o->cpu,
                 "every run's process on CPU C (default start: the CPU this program starts on; "
                 "none: wherever the "
                 "scheduler puts it)");
  c->add_option("--keep", o->keep, "keep the runs' reports, logs and the recording in DIR")
      ->type_name("DIR");
  c->add_flag("--show-output", o->show_output,
              "the renderer's standard error on this one's (default: kept in the run's log)");
  c->add_option("CMD", o->cmd, "the renderer's command and its arguments, after '--'")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  return {c, [o] { return run_measure(*o); }};
}

}  // namespace rayprobe::cli
