// `rayprobe run`: the minimum test output of RSAs on scenes under the SPD testing procedure —
// build, counted run with recording, timed runs and replays of the ideal RSA, repeated — printed
// as paper-style tables (one per RSA: rows are scenes) and written as JSON/CSV/Markdown/LaTeX.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#if defined(__linux__)
#include <sched.h>
#endif

#include <rayprobe/method/compare.hpp>
#include <rayprobe/method/consistency.hpp>
#include <rayprobe/method/ideal_pool.hpp>
#include <rayprobe/method/machine.hpp>
#include <rayprobe/method/performance_model.hpp>
#include <rayprobe/method/report.hpp>
#include <rayprobe/method/text_table.hpp>
#include <rayprobe/rsa/registry.hpp>
#include <rayprobe/scene/prepared.hpp>
#include <rayprobe/tp/experiment.hpp>
#include <rayprobe/tp/image.hpp>
#include <rayprobe/tp/progress.hpp>
#include <rayprobe/tp/scene_experiments.hpp>
#include <rayprobe/tp/settings.hpp>

#include "atomic_output.hpp"
#include "commands.hpp"
#include "options.hpp"
#include "rsa_build.hpp"
#include "run_specs.hpp"

namespace rayprobe::cli {

namespace {

/// Pins the calling thread, and so every thread it starts from now on, to CPU `cpu` (< 0: the
/// one it runs on). Returns the CPU, or -1 where the platform cannot pin.
int pin_to_cpu(int cpu) {
#if defined(__linux__)
  if (cpu < 0) cpu = sched_getcpu();
  if (cpu < 0 || cpu >= CPU_SETSIZE) return -1;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (sched_setaffinity(0, sizeof set, &set) == 0) return cpu;
#else
  (void)cpu;
#endif
  return -1;
}

std::string build_kind() {
#ifdef NDEBUG
  return "optimised (NDEBUG)";
#else
  return "unoptimised or with assertions (no NDEBUG): times are not representative";
#endif
}

std::string file_stem(const std::string& scene_name) {
  std::string s;
  for (char c : scene_name) s += (c == ':' || c == '/' || c == '\\' || c == ' ') ? '_' : c;
  return s;
}

/// The invariants of every scene (identical for every RSA) as a small table.
void print_invariants(const std::vector<std::pair<std::string, tp::ray_counts>>& rows,
                      std::ostream& out) {
  rayprobe::text_table g;
  g.title =
      "Invariants of the testing procedure (issued/hit per query kind; identical for every RSA)";
  g.header = {"scene",     "primary", "eye hits", "reflected",
              "refracted", "tir",     "shadow",   "occluded"};
  g.left = {true, false, false, false, false, false, false, false};
  for (const auto& [scene, c] : rows)
    g.rows.push_back({scene, std::to_string(c.issued_of(query_kind::primary)),
                      std::to_string(c.hits_of(query_kind::primary)),
                      std::to_string(c.issued_of(query_kind::reflected)),
                      std::to_string(c.issued_of(query_kind::refracted)), std::to_string(c.tir),
                      std::to_string(c.issued_of(query_kind::shadow)),
                      std::to_string(c.hits_of(query_kind::shadow))});
  rayprobe::render_text(g, out);
}

/// The performance model of one RSA's rows (explain_times): each scene's TR − TAPP predicted
/// from costs fitted on the other scenes, the error, and the terms that were needed.
void print_model(const std::string& rsa, const scene_model& m, std::ostream& out) {
  if (!m.valid()) {
    out << "Performance model (docs/method.md §3): none (" << m.why_not << ")\n";
    return;
  }
  rayprobe::text_table g;
  std::string terms = m.measured_tests ? "T_IT as measured" : "";
  for (std::size_t k = 0; k < m.terms.size(); ++k) {
    const double c = m.costs.empty() ? std::nan("") : m.costs[k];
    terms += (terms.empty() ? "" : " + ") + std::string(name(m.terms[k])) + " × " +
             number::fixed(c * 1e9, 2) + " ns";
  }
  g.title = "Performance model (docs/method.md §3) of " + rsa + ": TR − TAPP = " + terms +
            " (per query; costs fitted on all scenes)";
  g.header = {"scene", "TR-TAPP[s]", "predicted[s]", "of which T_IT[s]", "error", "error of TR"};
  g.left = {true, false, false, false, false, false};
  std::size_t worst = 0, uncertain = 0;
  for (std::size_t i = 0; i < m.scenes.size(); ++i) {
    const scene_prediction& s = m.scenes[i];
    if (std::fabs(s.error) > std::fabs(m.scenes[worst].error)) worst = i;
    char e[32], te[32];
    std::snprintf(e, sizeof e, "%+.1f%%", s.error * 100);
    std::snprintf(te, sizeof te, "%+.1f%%", s.tr_error * 100);
    g.rows.push_back({s.scene, number::significant(s.measured, 3),
                      number::significant(s.predicted, 3),
                      m.measured_tests
                          ? number::significant(s.tests, 3) + (s.tests_uncertain ? "!" : "")
                          : "-",
                      e, te});
    uncertain += s.tests_uncertain;
  }
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "each scene predicted with the costs fitted on the other scenes: rms error %.1f%%, "
                "largest %+.1f%% (%s); noise (median CV of TR − TAPP) %.1f%%",
                m.rms_error * 100, m.scenes[worst].error * 100, m.scenes[worst].scene.c_str(),
                m.noise * 100);
  g.footnotes.push_back(buf);
  if (uncertain > 0)
    g.footnotes.push_back("T_IT! (" + std::to_string(uncertain) + " of " +
                          std::to_string(m.scenes.size()) +
                          " scenes): that row's YRAT is flagged, so the T_IT its prediction "
                          "rests on is uncertain (the reason is under the RSA's table)");
  std::string tried =
      "terms tried (held-out rms error; a term is kept only where it lowers it by "
      "more than the noise, at least 1%):";
  for (const auto& [t, e] : m.tried)
    tried += " " + t +
             (std::isnan(e) ? " no fit without a negative cost;"
                            : " " + number::fixed(e * 100, 1) + "%;");
  tried.pop_back();
  g.footnotes.push_back(tried);
  rayprobe::render_text(g, out);
}

/// The options of `rayprobe run`.
struct run_options {
  std::vector<scene_spec> scenes = parse_scene_list(paper_scene_list());
  std::vector<std::string> rsas = {"grid", "kdtree", "bvh"};
  int threads = 1, resolution = 0;
  repeat_options repeats;
  tp::spd_tmin_estimator estimator;
  t_it_estimator tit = t_it_estimator::per_call;
  bool nearest_occluder = true;
  tp::run_order order = tp::run_order::turns;
  tp::ideal_mode ideal = tp::ideal_mode::pooled;
  tp::run_clock clock = tp::run_clock::thread_cpu;
  cpu_choice cpu;
  output_options out;
  std::string image_dir, recordings, compare_pair;
};

/// What the options imply once checked together: the RSAs to compare, where the runs go.
struct run_plan {
  std::string compare_a, compare_b;
  std::string cpu_text = "not pinned (the scheduler places every thread)";
};

run_plan check_options(const run_options& o) {
  run_plan p;
  if (o.clock == tp::run_clock::wall && o.threads != 1)
    throw command_line_error(
        "--clock wall times runs of one thread only (a parallel run's wall time and its tests' "
        "summed CPU time are two time bases): use --threads 1, or the thread-cpu clock");
  if (o.scenes.empty() || o.rsas.empty()) throw command_line_error("nothing to measure");
  if (!o.compare_pair.empty()) {
    const auto slash = o.compare_pair.find('/');
    if (slash == std::string::npos)
      throw command_line_error("--compare takes A/B, two RSA specs of --rsa");
    p.compare_a = o.compare_pair.substr(0, slash);
    p.compare_b = o.compare_pair.substr(slash + 1);
    for (const std::string& x : {p.compare_a, p.compare_b})
      if (std::find(o.rsas.begin(), o.rsas.end(), x) == o.rsas.end())
        throw command_line_error("--compare: '" + x + "' is not one of the RSAs of --rsa");
  }
  // One CPU for every run of a one-thread measurement: the cores of a virtual machine can differ
  // in speed (here the batch re-timing of lattice:12 took 31 ms on one and 45 ms on the other),
  // and RSAs taking turns on threads of their own moved between them at every turn.
  if (o.cpu.how == cpu_choice::kind::none) return p;
  const int want = o.cpu.how == cpu_choice::kind::number ? o.cpu.number : -1;
  if (o.threads != 1) {
    if (want >= 0)
      throw command_line_error("--cpu N pins runs of one thread only: use --threads 1");
    return p;
  }
  const int got = pin_to_cpu(want);
  if (want >= 0 && got != want)
    throw command_line_error("cannot run on CPU " + std::to_string(want) +
                             " (not one of this process's)");
  if (got >= 0)
    p.cpu_text = "every run on CPU " + std::to_string(got) + " (cores may differ in speed)";
  return p;
}

/// Whether TB is the second of two builds: with warm-up runs, a warm-up build too.
bool warm_build(const run_options& o) { return o.repeats.warmup > 0; }

/// The settings lines of every table.
std::vector<std::pair<std::string, std::string>> settings_lines(const run_options& o,
                                                                const run_plan& p) {
  const int k = o.repeats.repeats;
  std::vector<std::pair<std::string, std::string>> settings = {
      {"testing procedure",
       "SPD ray tracer (docs/method.md §6): corner rays, depth 5, Whitted shading"},
      {"threads", std::to_string(o.threads == 0 ? std::thread::hardware_concurrency()
                                                : static_cast<unsigned>(o.threads))},
      {"repeats", std::to_string(k) + " timed runs and " + std::to_string(k) + " replays after " +
                      std::to_string(o.repeats.warmup) + " of each discarded (warm-up)" +
                      (warm_build(o) ? ", TB the second of two builds; " : "; ") +
                      (o.repeats.summary == repeat_summary::fastest
                           ? "each time its fastest repeat, TAPP and the ratios from those"
                           : "each figure the median of its repeats")},
      {"order", o.order == tp::run_order::turns
                    ? "on each scene the RSAs take turns, one repeat each (a slow spell of the "
                      "machine falls on all alike)"
                    : "each RSA's experiment whole, one after another"},
      {"time base",
       o.clock == tp::run_clock::wall
           ? "wall clock (steady_clock) around each run and the build, one thread"
           : "work: CPU time summed over the threads of each run (TR, TR_MIN, TMIN_RSA, T_IT), the "
             "process's CPU time over the build (TB); TR_wall (JSON, CSV) is the timed runs' wall "
             "time"},
      {"TMIN_RSA", name(o.estimator) + " (docs/cli.md: the estimators)"},
      {"T_IT (YRAT)", tp::t_it_estimator_text(o.tit)},
      {"shadow replays", tp::occluder_text(o.nearest_occluder)},
      {"ideal RSA",
       o.ideal == tp::ideal_mode::pooled
           ? "one per scene: every replay on the scene's ideal-RSA thread; where the RSAs' "
             "recordings are "
             "identical their replays are pooled (each repeat's TMIN_RSA and TAPP the median over "
             "the RSAs)"
           : "one per scene, every replay on its thread; each RSA's row from its own replays"},
      {"CPU", p.cpu_text},
      {"machine", rayprobe::machine_text()},
      {"compiler", rayprobe::compiler_text()},
      {"build", build_kind()},
  };
  if (o.resolution)
    settings.push_back({"resolution", std::to_string(o.resolution) + " (not the SPD's 512)"});
  return settings;
}

tp::scene_settings scene_settings_of(const run_options& o) {
  tp::scene_settings st;
  tp::experiment_settings& e = st.experiment;
  e.tp.threads = static_cast<unsigned>(o.threads);
  e.tp.resolution = o.resolution;
  e.repeats = o.repeats.repeats;
  e.warmup = o.repeats.warmup;
  e.warm_build = warm_build(o);
  e.max_cv = o.repeats.max_cv;
  e.summary = o.repeats.summary;
  e.estimator = o.estimator;
  e.t_it = o.tit;
  e.nearest_occluder = o.nearest_occluder;
  e.clock = o.clock;
  st.order = o.order;
  st.ideal = o.ideal;
  return st;
}

void create_directory(const std::string& dir, const char* what) {
  if (dir.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw io_error("rayprobe.run", std::string("cannot create the ") + what + " directory " + dir +
                                       ": " + ec.message());
}

/// Every row, by RSA and all together, and what the scenes showed.
struct run_tables {
  std::map<std::string, result_table> by_rsa;  // key: the spec as given
  result_table all{"Minimum test output", {}, {}};
  rsa_models models;  // the performance model of each RSA's rows
  std::vector<std::pair<std::string, tp::ray_counts>> invariants;
  std::vector<std::string> same_recordings,
      other_recordings;  // scenes, by whether the RSAs' recordings agree
};

/// One line per experiment on standard error, and the notes of its scene.
void report_scene(const tp::scene_result& r, std::size_t& done, std::size_t total, bool tty) {
  for (const tp::scene_rsa& x : r.rsas) {
    ++done;
    std::string rec_note;
    if (x.result.recording_bytes) {
      char buf[160];
      std::snprintf(buf, sizeof buf, ", recording %.2f bytes/query in %s (blocks read in %.3f s)",
                    static_cast<double>(x.result.recording_bytes) /
                        static_cast<double>(std::max<std::uint64_t>(1, x.result.recorded_queries)),
                    x.recording_file.c_str(), x.result.load_seconds);
      rec_note = buf;
    }
    std::fprintf(stderr, "%s[%zu/%zu] %s %s: %.1f s, %llu queries%s\n", tty ? "\r" : "", done,
                 total, r.scene.c_str(), x.result.row.rsa.c_str(), x.seconds,
                 static_cast<unsigned long long>(x.result.counted.counts.total()),
                 rec_note.c_str());
  }
  for (const std::string& n : r.notes)
    std::fprintf(stderr, "  note: %s %s\n", r.scene.c_str(), n.c_str());
}

/// Runs every scene's experiments into the tables.
void run_scenes(const run_options& o, run_tables& t) {
  tp::scene_settings st = scene_settings_of(o);
  const std::size_t total = o.scenes.size() * o.rsas.size();
  std::size_t done = 0;
  const bool tty = tp::stderr_is_terminal();
  for (const scene_spec& ss : o.scenes) {
    const scene::scene s = load_scene_spec(ss);
    const auto prepared = std::make_shared<const scene::prepared_scene>(s);
    if (!o.recordings.empty())
      st.recording_file = [&](const std::string& spec) {
        return o.recordings + "/" + file_stem(s.name) + "_" + file_stem(spec) + ".rprec";
      };
    st.progress = [&](std::size_t j, const char* phase, int i, int n) {
      if (tty)
        std::fprintf(stderr, "\r[%zu/%zu] %s %s: %s %d/%d        ", done + j + 1, total,
                     s.name.c_str(), o.rsas[j].c_str(), phase, i + 1, n);
    };
    tp::scene_result r = tp::run_scene_experiments(
        s, prepared, o.rsas,
        [&](const std::string& spec) {
          return build_rsa(spec, s, prepared, st.experiment.tp.threads);
        },
        st);
    report_scene(r, done, total, tty);
    if (!o.image_dir.empty() && !r.rsas.empty())
      tp::write_image(r.rsas.front().result.counted.picture,
                      o.image_dir + "/" + file_stem(s.name) + tp::preferred_image_extension());
    for (tp::scene_rsa& x : r.rsas) {
      t.by_rsa[x.spec].rows.push_back(x.result.row);
      t.all.rows.push_back(std::move(x.result.row));
    }
    if (r.invariants) t.invariants.emplace_back(s.name, *r.invariants);
    if (r.recordings == replays_known::same) t.same_recordings.push_back(s.name);
    if (r.recordings == replays_known::differ) t.other_recordings.push_back(s.name);
  }
}

/// The tables, the invariants, the ideal RSA's line and the comparison, on standard output.
void print_tables(const run_options& o, const run_plan& p, run_tables& t) {
  const output_format fmt = o.out.format;
  for (const std::string& spec : o.rsas) {
    result_table& x = t.by_rsa[spec];
    const std::string rsa = x.rows.empty() ? spec : x.rows.front().rsa;
    x.title = "Minimum test output: " + rsa;
    x.settings = t.all.settings;
    render(std::cout, x, fmt);
    const scene_model m = explain_times(x.rows);
    print_model(rsa, m, std::cout);
    t.models.push_back({rsa, m});
    std::cout << "\n";
  }
  print_invariants(t.invariants, std::cout);
  const std::size_t same = t.same_recordings.size(), compared = same + t.other_recordings.size();
  if (compared) {
    std::cout << "\nIdeal RSA: the RSAs' recordings are identical on " << same << " of " << compared
              << (o.ideal == tp::ideal_mode::pooled
                      ? " scenes (their replays make the same tests: pooled into one TMIN_RSA and "
                        "TAPP per scene)"
                      : " scenes (their replays make the same tests, so their YAPPs differ only by "
                        "the machine's noise)");
    if (!t.other_recordings.empty()) {
      std::cout << "; they differ on";
      for (const std::string& n : t.other_recordings) std::cout << " " << n;
    }
    std::cout << "\n";
  }
  if (p.compare_a.empty()) return;
  std::vector<comparison> cs;
  const auto& ta = t.by_rsa[p.compare_a].rows;
  const auto& tb = t.by_rsa[p.compare_b].rows;
  for (std::size_t i = 0; i < ta.size() && i < tb.size(); ++i) cs.push_back(compare(ta[i], tb[i]));
  std::cout << "\n";
  render(std::cout, cs, fmt,
         "Comparison (docs/method.md §7): " + (ta.empty() ? p.compare_a : ta.front().rsa) + " / " +
             (tb.empty() ? p.compare_b : tb.front().rsa));
}

int run_run(const run_options& o) {
  const run_plan p = check_options(o);
  run_tables t;
  t.all.settings = settings_lines(o, p);
  create_directory(o.recordings, "recording");
  create_directory(o.image_dir, "image");
  const auto t0 = std::chrono::steady_clock::now();
  run_scenes(o, t);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  print_tables(o, p, t);
  std::printf("\n%zu experiments in %.1f s\n", o.scenes.size() * o.rsas.size(), elapsed);
  write_outputs(o.out, [&](std::ostream& out, output_format f) {
    if (f == output_format::json || f == output_format::csv) {
      render(out, t.all, f, t.models);
      return;
    }
    for (const std::string& spec : o.rsas) {
      render(out, t.by_rsa[spec], f);
      out << "\n";
    }
  });
  return 0;
}

std::string rsa_names() {
  std::string k;
  for (const std::string& n : known_rsas()) k += (k.empty() ? "" : ", ") + n;
  return k;
}

}  // namespace

command add_run(CLI::App& program) {
  auto o = std::make_shared<run_options>();
  CLI::App* c = add_command(
      program, "run",
      "measure RSAs on scenes: the minimum test output (13 figures) per scene and RSA",
      "rayprobe run [--scenes LIST] [--rsa LIST] [--threads N] [--repeats K] [--warmup W] "
      "[--resolution R]\n"
      "             [--estimator E] [--tit-estimator E] [--occluder nearest|found] [--summary "
      "median|fastest]\n"
      "             [--order turns|sequence] [--ideal pooled|own] [--cpu start|none|N] [--json "
      "FILE] [--csv FILE]\n"
      "             [--markdown FILE] [--latex FILE] [--clock wall|thread-cpu] [--image DIR] "
      "[--recordings DIR]\n"
      "             [--compare A/B] [--format text|markdown|csv|json|latex]",
      "Measures RSAs on scenes by the method of Havran & Purgathofer: for each scene and RSA, the\n"
      "build (TB), a counted run that records the ideal RSA, then K timed runs (TR) interleaved\n"
      "with K replays of the ideal RSA (TR_MIN, TMIN_RSA). Prints one table per RSA with the 13\n"
      "figures of the minimum test output (rows are scenes, an Average row), the invariants of\n"
      "the testing procedure, and a check that YAPP agrees between RSAs per scene.\n"
      "\nScenes: SPD names with a size (tetra:6), a name alone (its paper size), or NFF/glTF "
      "files.\n"
      "RSAs: " +
          rsa_names() +
          "; with settings: grid:rule=woo,D=1 kdtree:ci=1,ct=1 bvh:width=2 (the binary BVH;\n"
          "the default is 4-wide, docs/bvh.md).\n"
          "Estimators of TMIN_RSA: batch (default: the replayed tests re-timed in CPU time), "
          "per-call,\n"
          "sampled:K, difference (docs/estimators.md compares them). Estimators of T_IT (YRAT): "
          "per-call\n"
          "(default: the RSA's own tests timed by cycle-counter timers in a run of their own) or\n"
          "cost-model (N_succ*C_succ + N_fail*C_fail from the replay's times).");
  add_parsed(*c, "--scenes", o->scenes, parse_scene_list, "LIST",
             "comma-separated scenes (default: the ten SPD scenes at paper size)");
  add_parsed(*c, "--rsa", o->rsas, parse_rsa_list, "LIST",
             "comma-separated RSA specs (default: grid,kdtree,bvh)");
  c->add_option("-j,--threads", o->threads,
                "threads of every run (default 1, as the method's reference runs; 0: all cores)")
      ->type_name("N")
      ->check(CLI::Range(0, 256));
  add_repeat_options(*c, o->repeats);
  c->add_option("-r,--resolution", o->resolution,
                "image side in pixels (default: the scene's, 512 for SPD)")
      ->type_name("R")
      ->check(CLI::Range(0, 16384));
  add_parsed(*c, "-e,--estimator", o->estimator, tp::parse_spd_tmin_estimator, "E",
             "TMIN_RSA estimator: batch (default), per-call, sampled:K or difference");
  add_choice(*c, "--tit-estimator", o->tit, parse_t_it_estimator, {"per-call", "cost-model"}, "E",
             "T_IT estimator: per-call (default) or cost-model");
  add_choice(
      *c, "--occluder", o->nearest_occluder, [](const std::string& s) { return s == "nearest"; },
      {"nearest", "found"}, "O",
      "shadow replays test the nearest object on the ray (default: the same for every RSA) or the "
      "occluder "
      "the RSA found");
  add_choice(*c, "--order", o->order, tp::parse_run_order, tp::run_order_names(), "O",
             "on each scene the RSAs' repeats take turns (default: a slow spell of the machine "
             "falls on all alike) "
             "or each RSA's experiment runs whole, one after another");
  add_choice(
      *c, "--ideal", o->ideal, tp::parse_ideal_mode, tp::ideal_mode_names(), "I",
      "pooled (default: where the RSAs' recordings of a scene are identical, their replays are "
      "repeats of "
      "one ideal RSA, pooled into the scene's TMIN_RSA and TAPP) or own (each RSA's own replays)");
  add_cpu_option(
      *c, o->cpu,
      "with --threads 1, every run on CPU C (default start: the CPU the program starts on; none: "
      "wherever the scheduler moves it)");
  add_choice(*c, "--clock", o->clock, tp::parse_run_clock, tp::run_clock_names(), "C",
             "the time base: thread-cpu (default: every time is CPU time summed over the run's "
             "threads, whatever "
             "their number) or wall (one thread only)");
  add_output_options(*c, o->out, "every row");
  c->add_option("--image", o->image_dir,
                "write each scene's image (from the first RSA's counted run) into DIR")
      ->type_name("DIR");
  c->add_option("--recordings", o->recordings,
                "keep each recording in DIR/<scene>_<rsa>.rprec and stream the replays from it")
      ->type_name("DIR");
  c->add_option("--compare", o->compare_pair,
                "print the docs/method.md §7 comparison of RSA A against RSA B (specs as in --rsa)")
      ->type_name("A/B");
  return {c, [o] { return run_run(*o); }};
}

}  // namespace rayprobe::cli
