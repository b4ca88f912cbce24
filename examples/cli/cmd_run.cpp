// `rayprobe run`: the minimum test output of RSAs on scenes under the SPD testing procedure —
// build, counted run with recording, timed runs and replays of the ideal RSA, repeated — printed
// as paper-style tables (one per RSA: rows are scenes) and written as JSON/CSV/Markdown/LaTeX.

#include <chrono>
#include <algorithm>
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
#include <rayprobe/method/text_table.hpp>
#include <rayprobe/method/machine.hpp>
#include <rayprobe/method/ideal_pool.hpp>
#include <rayprobe/method/performance_model.hpp>
#include <rayprobe/method/report.hpp>
#include <rayprobe/rsa/registry.hpp>
#include <rayprobe/scene/prepared.hpp>
#include <rayprobe/tp/experiment.hpp>
#include <rayprobe/tp/image.hpp>
#include <rayprobe/tp/progress.hpp>

#include "args.hpp"
#include "atomic_output.hpp"
#include "commands.hpp"
#include "rsa_build.hpp"
#include "run_specs.hpp"
#include "turns.hpp"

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

void write_table(const std::string& path, const result_table& t, output_format f) {
  atomic_output out(path);
  render(out.stream(), t, f);
  out.commit();
}

/// The invariants of every scene (identical for every RSA) as a small table.
void print_invariants(const std::vector<std::pair<std::string, tp::ray_counts>>& rows, std::ostream& out) {
  rayprobe::text_table g;
  g.title = "Invariants of the testing procedure (issued/hit per query kind; identical for every RSA)";
  g.header = {"scene", "primary", "eye hits", "reflected", "refracted", "tir", "shadow", "occluded"};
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

/// The fitted costs of the performance model and how well they predict TR.
void print_fit(const cost_fit& f, std::ostream& out) {
  if (!f.valid()) {
    out << "Performance model: no fit (" << f.why_not << ")\n";
    return;
  }
  char buf[256];
  if (f.model == "eq. 1")
    std::snprintf(buf, sizeof buf, "Performance model (docs/method.md §3, eq. 1): C_IT = %.2f ns per test, C_TS = %.2f ns per step",
                  f.C_IT * 1e9, f.C_TS * 1e9);
  else
    std::snprintf(buf, sizeof buf,
                  "Performance model (docs/method.md §3, eq. 2; eq. 1 erred beyond the noise): C_succ = %.2f ns, "
                  "C_fail = %.2f ns per test, C_TS = %.2f ns per step",
                  f.C_succ * 1e9, f.C_fail * 1e9, f.C_TS * 1e9);
  out << buf << "\n";
  std::size_t worst = 0;
  for (std::size_t i = 0; i < f.error.size(); ++i)
    if (std::fabs(f.error[i]) > std::fabs(f.error[worst])) worst = i;
  std::snprintf(buf, sizeof buf, "  TR predicted within %.1f%% (largest on %s: %+.1f%%); run-to-run noise (median CV of TR) %.1f%%",
                f.max_abs_error * 100, f.scenes[worst].c_str(), f.error[worst] * 100, f.noise * 100);
  out << buf << "\n";
}

}  // namespace

int run_run(const std::vector<std::string>& argv) {
  std::string scenes = paper_scene_list(), rsas = "grid,kdtree,bvh", estimator = "batch", tit = "per-call";
  std::string json, csv, markdown, latex, image_dir, format = "text", recordings, compare_pair, clock = "thread-cpu";
  std::string occluder = "nearest", summary = "median", order_name = "turns", ideal_name = "pooled", cpu_name = "start";
  int threads = 1, repeats = 5, resolution = 0, warmup = 1;
  double max_cv = 0.05;
  arg_parser args(
      "rayprobe run [--scenes LIST] [--rsa LIST] [--threads N] [--repeats K] [--warmup W] [--resolution R]\n"
      "             [--estimator E] [--tit-estimator E] [--occluder nearest|found] [--summary median|fastest]\n"
      "             [--order turns|sequence] [--ideal pooled|own] [--cpu start|none|N] [--json FILE] [--csv FILE] [--markdown FILE] [--latex FILE]\n"
      "             [--clock wall|thread-cpu] [--image DIR] [--recordings DIR] [--compare A/B] [--format text|markdown|csv|json|latex]",
      "Measures RSAs on scenes by the method of Havran & Purgathofer: for each scene and RSA, the\n"
      "build (TB), a counted run that records the ideal RSA, then K timed runs (TR) interleaved\n"
      "with K replays of the ideal RSA (TR_MIN, TMIN_RSA). Prints one table per RSA with the 13\n"
      "figures of the minimum test output (rows are scenes, an Average row), the invariants of\n"
      "the testing procedure, and a check that YAPP agrees between RSAs per scene.\n"
      "\nScenes: SPD names with a size (tetra:6), a name alone (its paper size), or NFF/glTF files.\n"
      "RSAs: " + [] {
        std::string k;
        for (const std::string& n : known_rsas()) k += (k.empty() ? "" : ", ") + n;
        return k;
      }() + "; with settings: grid:rule=woo,D=1 kdtree:ci=1,ct=1.\n"
      "Estimators of TMIN_RSA: batch (default: the replayed tests re-timed in CPU time), per-call,\n"
      "sampled:K, difference (docs/estimators.md compares them). Estimators of T_IT (YRAT): per-call\n"
      "(default: the RSA's own tests timed by cycle-counter timers in a run of their own) or\n"
      "cost-model (N_succ*C_succ + N_fail*C_fail from the replay's times).");
  args.option("scenes", 0, "LIST", "comma-separated scenes (default: the ten SPD scenes at paper size)", &scenes)
      .option("rsa", 0, "LIST", "comma-separated RSA specs (default: grid,kdtree,bvh)", &rsas)
      .option("threads", 'j', "N", "threads of every run (default 1, as the method's reference runs)", &threads)
      .option("repeats", 'k', "K", "timed runs and replays per experiment (default 5)", &repeats)
      .option("warmup", 0, "W", "timed runs and replays before the repeats, discarded (default 1: the first runs' one-off costs)", &warmup)
      .option("resolution", 'r', "R", "image side in pixels (default: the scene's, 512 for SPD)", &resolution)
      .option("estimator", 'e', "E", "TMIN_RSA estimator: batch (default), per-call, sampled:K or difference", &estimator)
      .option("tit-estimator", 0, "E", "T_IT estimator: per-call (default) or cost-model", &tit)
      .option("occluder", 0, "O", "shadow replays test the nearest object on the ray (default: the same for every RSA) or the occluder the RSA found", &occluder)
      .option("summary", 0, "S", "each time figure's value: the median of its repeats (default) or the fastest repeat", &summary)
      .option("order", 0, "O", "on each scene the RSAs' repeats take turns (default: a slow spell of the machine falls on all alike) or each RSA's experiment runs whole, one after another", &order_name)
      .option("ideal", 0, "I", "pooled (default: where the RSAs' recordings of a scene are identical, their replays are repeats of one ideal RSA, pooled into the scene's TMIN_RSA and TAPP) or own (each RSA's own replays)", &ideal_name)
      .option("cpu", 0, "C", "with --threads 1, every run on CPU C (default start: the CPU the program starts on; none: wherever the scheduler moves it)", &cpu_name)
      .option("clock", 0, "C", "the time base: thread-cpu (default: every time is CPU time summed over the run's threads, whatever their number) or wall (one thread only)", &clock)
      .option("max-cv", 0, "CV", "flag time figures whose spread over repeats exceeds CV (default 0.05)", &max_cv)
      .option("json", 0, "FILE", "write every row as JSON", &json)
      .option("csv", 0, "FILE", "write every row as CSV", &csv)
      .option("markdown", 0, "FILE", "write the tables as Markdown", &markdown)
      .option("latex", 0, "FILE", "write the tables as LaTeX", &latex)
      .option("image", 0, "DIR", "write each scene's image (from the first RSA's counted run) into DIR", &image_dir)
      .option("recordings", 0, "DIR", "keep each recording in DIR/<scene>_<rsa>.rprec and stream the replays from it", &recordings)
      .option("compare", 0, "A/B", "print the docs/method.md §7 comparison of RSA A against RSA B (specs as in --rsa)", &compare_pair)
      .option("format", 'f', "FMT", "format of the tables on standard output (default text)", &format);
  if (!args.parse(argv)) {
    std::cout << args.help();
    return 0;
  }
  if (threads < 0 || threads > 256) throw command_line_error("--threads must be in 0..256 (0: all cores)", args.usage());
  if (repeats < 1 || repeats > 1000) throw command_line_error("--repeats must be in 1..1000", args.usage());
  if (warmup < 0 || warmup > 100) throw command_line_error("--warmup must be in 0..100", args.usage());
  if (resolution < 0 || resolution > 16384) throw command_line_error("--resolution must be in 1..16384", args.usage());
  if (!(max_cv > 0)) throw command_line_error("--max-cv must be positive", args.usage());
  if (occluder != "nearest" && occluder != "found") throw command_line_error("--occluder must be nearest or found", args.usage());
  if (order_name != "turns" && order_name != "sequence") throw command_line_error("--order must be turns or sequence", args.usage());
  const bool interleave = order_name == "turns";
  if (ideal_name != "pooled" && ideal_name != "own") throw command_line_error("--ideal must be pooled or own", args.usage());
  const bool pool = ideal_name == "pooled";
  // One CPU for every run of a one-thread measurement: the cores of a virtual machine can differ
  // in speed (here the batch re-timing of lattice:12 took 31 ms on one and 45 ms on the other),
  // and RSAs taking turns on threads of their own moved between them at every turn.
  std::string cpu_text = "not pinned (the scheduler places every thread)";
  if (cpu_name != "none") {
    int want = -1;
    if (cpu_name != "start") {
      char* end = nullptr;
      const long v = std::strtol(cpu_name.c_str(), &end, 10);
      if (cpu_name.empty() || *end || v < 0 || v > 4095)
        throw command_line_error("--cpu must be start, none or a CPU number", args.usage());
      want = static_cast<int>(v);
    }
    if (threads != 1) {
      if (want >= 0) throw command_line_error("--cpu N pins runs of one thread only: use --threads 1", args.usage());
    } else {
      const int got = pin_to_cpu(want);
      if (want >= 0 && got != want)
        throw command_line_error("cannot run on CPU " + cpu_name + " (not one of this process's)", args.usage());
      if (got >= 0)
        cpu_text = "every run on CPU " + std::to_string(got) + " (cores may differ in speed)";
    }
  }
  if (summary != "median" && summary != "fastest") throw command_line_error("--summary must be median or fastest", args.usage());
  if (clock != "wall" && clock != "thread-cpu") throw command_line_error("--clock must be wall or thread-cpu", args.usage());
  if (clock == "wall" && threads != 1)
    throw command_line_error("--clock wall times runs of one thread only (a parallel run's wall time and its tests' "
                             "summed CPU time are two time bases): use --threads 1, or the thread-cpu clock",
                             args.usage());
  output_format fmt;
  try {
    fmt = parse_output_format(format);
    tp::check_estimator(estimator);
    tp::check_t_it_estimator(tit);
  } catch (const usage_error& e) {
    throw command_line_error(e.message(), args.usage());
  }
  const std::vector<scene_spec> scene_list = parse_scene_list(scenes);
  const std::vector<std::string> rsa_list = parse_rsa_list(rsas);
  if (scene_list.empty() || rsa_list.empty()) throw command_line_error("nothing to measure", args.usage());
  std::string compare_a, compare_b;
  if (!compare_pair.empty()) {
    const auto slash = compare_pair.find('/');
    if (slash == std::string::npos) throw command_line_error("--compare takes A/B, two RSA specs of --rsa", args.usage());
    compare_a = compare_pair.substr(0, slash);
    compare_b = compare_pair.substr(slash + 1);
    for (const std::string& x : {compare_a, compare_b})
      if (std::find(rsa_list.begin(), rsa_list.end(), x) == rsa_list.end())
        throw command_line_error("--compare: '" + x + "' is not one of the RSAs of --rsa", args.usage());
  }

  tp::experiment_settings st;
  st.tp.threads = static_cast<unsigned>(threads);
  st.tp.resolution = resolution;
  st.repeats = repeats;
  st.warmup = warmup;
  st.estimator = estimator;
  st.t_it_estimator = tit;
  st.nearest_occluder = occluder == "nearest";
  st.max_cv = max_cv;
  st.summary = summary == "fastest" ? repeat_summary::fastest : repeat_summary::median;
  st.clock = clock;

  std::vector<std::pair<std::string, std::string>> settings = {
      {"testing procedure", "SPD ray tracer (docs/method.md §6): corner rays, depth 5, Whitted shading"},
      {"threads", std::to_string(threads == 0 ? std::thread::hardware_concurrency() : static_cast<unsigned>(threads))},
      {"repeats", std::to_string(repeats) + " timed runs and " + std::to_string(repeats) + " replays after " +
                      std::to_string(warmup) + " of each discarded (warm-up); " +
                      (st.summary == repeat_summary::fastest
                           ? "each time its fastest repeat, TAPP and the ratios from those"
                           : "each figure the median of its repeats")},
      {"order", interleave ? "on each scene the RSAs take turns, one repeat each (a slow spell of the machine falls on all alike)"
                           : "each RSA's experiment whole, one after another"},
      {"time base", clock == "wall"
                        ? "wall clock (steady_clock) around each run and the build, one thread"
                        : "work: CPU time summed over the threads of each run (TR, TR_MIN, TMIN_RSA, T_IT), the "
                          "process's CPU time over the build (TB); TR_wall (JSON, CSV) is the timed runs' wall time"},
      {"TMIN_RSA", estimator + " (docs/cli.md: the estimators)"},
      {"T_IT (YRAT)", tp::t_it_estimator_text(tit)},
      {"shadow replays", tp::occluder_text(st.nearest_occluder)},
      {"ideal RSA", pool ? "one per scene: every replay on the scene's ideal-RSA thread; where the RSAs' recordings are "
                           "identical their replays are pooled (each repeat's TMIN_RSA and TAPP the median over the RSAs)"
                         : "one per scene, every replay on its thread; each RSA's row from its own replays"},
      {"CPU", cpu_text},
      {"machine", rayprobe::machine_text()},
      {"compiler", rayprobe::compiler_text()},
      {"build", build_kind()},
  };
  if (resolution) settings.push_back({"resolution", std::to_string(resolution) + " (not the SPD's 512)"});

  std::map<std::string, result_table> by_rsa;  // key: the spec as given
  result_table all{"Minimum test output", settings, {}};
  std::vector<std::pair<std::string, tp::ray_counts>> invariants;
  for (const std::string& dir : {recordings}) {
    if (dir.empty()) continue;
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw io_error("rayprobe.run", "cannot create the recording directory " + dir + ": " + ec.message());
  }
  if (!image_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(image_dir, ec);
    if (ec) throw io_error("rayprobe.run", "cannot create the image directory " + image_dir + ": " + ec.message());
  }
  const std::size_t total = scene_list.size() * rsa_list.size();
  std::size_t done = 0;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::string> same_recordings, other_recordings;  // scenes, by whether the RSAs' recordings agree
  for (const scene_spec& ss : scene_list) {
    const scene::scene s = load_scene_spec(ss);
    const auto prepared = std::make_shared<const scene::prepared_scene>(s);
    // Every replay of the scene in one place: on a thread of the ideal RSA's own when the RSAs'
    // experiments take turns on threads of their own, else on this thread, where they all run.
    const auto ideal = std::make_shared<tp::shared_ideal>(prepared, interleave && rsa_list.size() > 1);
    std::vector<std::size_t> rows_here;
    std::vector<std::uint64_t> digests;  // of each row's recording
    // Applies fn to each of this scene's rows, in the table of all rows and in each RSA's table.
    auto each_scene_row = [&](auto&& fn) {
      for (std::size_t i : rows_here) fn(all.rows[i]);
      for (auto& [spec, t] : by_rsa)
        for (auto& row : t.rows)
          if (row.scene == s.name) fn(row);
    };
    // The invariants of the first RSA with exact tests are the scene's; every exact RSA must give
    // them, an RSA with float tests (native Embree) may differ on rare grazing rays, which its row
    // then says. Rows of such RSAs met before an exact one wait for the comparison.
    const tp::ray_counts* first_counts = nullptr;
    tp::ray_counts first;
    bool image_written = false;
    std::vector<std::pair<std::size_t, tp::ray_counts>> inexact_rows;  // index in all.rows, counts
    auto note_inexact = [&](std::size_t row, const tp::ray_counts& c) {
      if (c == first) return;
      const std::string what = "invariants differ from the exact RSAs' (its float tests on grazing rays): " +
                               c.str() + " against " + first.str();
      all.rows[row].notes.push_back(what);
      for (auto& [spec2, t] : by_rsa)
        for (auto& row2 : t.rows)
          if (row2.scene == s.name && row2.rsa == all.rows[row].rsa) row2.notes.push_back(what);
      std::fprintf(stderr, "  note: %s %s: %s\n", s.name.c_str(), all.rows[row].rsa.c_str(), what.c_str());
    };
    // The scene's experiments: in turns (each on a thread of its own, one running at a time), or
    // one after another.
    const std::size_t nr = rsa_list.size();
    const bool tty = tp::stderr_is_terminal();
    std::vector<tp::experiment_result> results(nr);
    std::vector<std::string> files(nr);
    std::vector<char> exacts(nr, 1);
    std::vector<double> seconds(nr, 0);
    std::vector<std::exception_ptr> errors(nr);
    turns order(nr);
    auto run_one = [&](std::size_t j) {
      const std::string& spec = rsa_list[j];
      tp::experiment_settings sj = st;
      sj.ideal = ideal;
      sj.progress = [&, j](const char* phase, int i, int n) {
        const std::string ph = phase;
        if (interleave) order.take(j, ph == "build" || ph == "counted" || ph == "warm-up" ? 0 : i + 1);
        if (tty)
          std::fprintf(stderr, "\r[%zu/%zu] %s %s: %s %d/%d        ", done + j + 1, total, s.name.c_str(),
                       spec.c_str(), phase, i + 1, n);
      };
      sj.recording_file = files[j] =
          recordings.empty() ? std::string() : recordings + "/" + file_stem(s.name) + "_" + file_stem(spec) + ".rprec";
      const auto e0 = std::chrono::steady_clock::now();
      try {
        results[j] = tp::run_spd_experiment(
            s, prepared,
            [&] {
              tp::rsa_under_test u = build_rsa(spec, s, prepared, sj.tp.threads);
              exacts[j] = u.exact_tests;
              return u;
            },
            sj);
      } catch (...) {
        errors[j] = std::current_exception();
      }
      if (interleave) {
        order.finish(j);
        seconds[j] = order.seconds(j);
      } else {
        seconds[j] = std::chrono::duration<double>(std::chrono::steady_clock::now() - e0).count();
      }
    };
    if (interleave && nr > 1) {
      std::vector<std::thread> threads_here;
      for (std::size_t j = 0; j < nr; ++j) threads_here.emplace_back(run_one, j);
      for (auto& t : threads_here) t.join();
    } else {
      for (std::size_t j = 0; j < nr; ++j) run_one(j);
    }
    for (const auto& e : errors)
      if (e) std::rethrow_exception(e);
    // One ideal RSA per scene: the RSAs whose recordings are identical (and hold no recorded hits
    // of their own) replayed the same tests, so their replays are repeats of one measurement.
    if (pool) {
      std::map<std::uint64_t, std::vector<std::size_t>> by_digest;
      for (std::size_t j = 0; j < nr; ++j)
        if (exacts[j]) by_digest[results[j].recording_digest].push_back(j);
      for (const auto& [digest, group] : by_digest) {
        if (group.size() < 2) continue;
        std::vector<observations*> obs;
        for (std::size_t j : group) obs.push_back(&results[j].observed);
        pool_ideal(obs);
        for (std::size_t j : group) results[j].row = compute(results[j].observed);
      }
    }
    for (std::size_t j = 0; j < nr; ++j) {
      const std::string& spec = rsa_list[j];
      tp::experiment_result& r = results[j];
      const bool exact = exacts[j];
      const double secs = seconds[j];
      ++done;
      std::string rec_note;
      if (r.recording_bytes) {
        char buf[160];
        std::snprintf(buf, sizeof buf, ", recording %.2f bytes/query in %s (blocks read in %.3f s)",
                      static_cast<double>(r.recording_bytes) / static_cast<double>(std::max<std::uint64_t>(1, r.recorded_queries)),
                      files[j].c_str(), r.load_seconds);
        rec_note = buf;
      }
      std::fprintf(stderr, "%s[%zu/%zu] %s %s: %.1f s, %llu queries%s\n", tty ? "\r" : "", done, total,
                   s.name.c_str(), r.row.rsa.c_str(), secs,
                   static_cast<unsigned long long>(r.counted.counts.total()), rec_note.c_str());
      if (!image_written && !image_dir.empty()) {
        const std::string path = image_dir + "/" + file_stem(s.name) + tp::preferred_image_extension();
        tp::write_image(r.counted.picture, path);
        image_written = true;
      }
      const std::size_t row = all.rows.size();
      by_rsa[spec].rows.push_back(r.row);
      rows_here.push_back(row);
      digests.push_back(r.recording_digest);
      all.rows.push_back(std::move(r.row));
      if (!exact) {
        if (first_counts) note_inexact(row, r.counted.counts);
        else inexact_rows.emplace_back(row, r.counted.counts);
      } else if (!first_counts) {
        first = r.counted.counts;
        first_counts = &first;
        invariants.emplace_back(s.name, first);
        for (const auto& [i, c] : inexact_rows) note_inexact(i, c);
      } else if (r.counted.counts != first) {
        throw divergence_error("rayprobe.run", s.name + ": " + all.rows[row].rsa + " gives invariants " +
                                                   r.counted.counts.str() + ", the first exact RSA gave " +
                                                   first.str() + " — one of the RSAs is wrong");
      }
    }
    if (!first_counts && !inexact_rows.empty()) invariants.emplace_back(s.name, inexact_rows.front().second);
    // YAPP must agree between RSAs on one scene (TAPP and TMIN_RSA do not depend on the RSA).
    std::vector<const figure*> yapps;
    for (std::size_t i : rows_here) yapps.push_back(&all.rows[i].YAPP);
    // Identical recordings make identical replays: then only the machine can part the YAPPs.
    replays_known replays = replays_known::unknown;
    if (digests.size() > 1) {
      const bool same = std::all_of(digests.begin(), digests.end(), [&](std::uint64_t d) { return d == digests.front(); });
      replays = same ? replays_known::same : replays_known::differ;
      (same ? same_recordings : other_recordings).push_back(s.name);
      if (!same)
        each_scene_row([](minimum_test_output& row) {
          row.notes.push_back("the RSAs' recordings differ on this scene: their replays test other objects on some queries");
        });
    }
    const std::string flag = yapp_disagreement(yapps, 0.05, replays);
    if (!flag.empty()) each_scene_row([&](minimum_test_output& row) { row.YAPP.with_flag(flag); });
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  for (const std::string& spec : rsa_list) {
    result_table& t = by_rsa[spec];
    t.title = "Minimum test output: " + (t.rows.empty() ? spec : t.rows.front().rsa);
    t.settings = settings;
    render(std::cout, t, fmt);
    print_fit(fit_costs(t.rows), std::cout);
    std::cout << "\n";
  }
  print_invariants(invariants, std::cout);
  if (!same_recordings.empty() || !other_recordings.empty()) {
    std::cout << "\nIdeal RSA: the RSAs' recordings are identical on " << same_recordings.size() << " of "
              << same_recordings.size() + other_recordings.size()
              << (pool ? " scenes (their replays make the same tests: pooled into one TMIN_RSA and TAPP per scene)"
                       : " scenes (their replays make the same tests, so their YAPPs differ only by the machine's noise)");
    if (!other_recordings.empty()) {
      std::cout << "; they differ on";
      for (const std::string& n : other_recordings) std::cout << " " << n;
    }
    std::cout << "\n";
  }
  if (!compare_a.empty()) {
    std::vector<comparison> cs;
    const auto& ta = by_rsa[compare_a].rows;
    const auto& tb = by_rsa[compare_b].rows;
    for (std::size_t i = 0; i < ta.size() && i < tb.size(); ++i) cs.push_back(compare(ta[i], tb[i]));
    std::cout << "\n";
    render(std::cout, cs, fmt,
           "Comparison (docs/method.md §7): " + (ta.empty() ? compare_a : ta.front().rsa) + " / " +
               (tb.empty() ? compare_b : tb.front().rsa));
  }
  std::printf("\n%zu experiments in %.1f s\n", total, elapsed);

  if (!json.empty()) write_table(json, all, output_format::json);
  if (!csv.empty()) write_table(csv, all, output_format::csv);
  if (!markdown.empty() || !latex.empty()) {
    for (const auto& [path, f] : {std::pair<std::string, output_format>{markdown, output_format::markdown},
                                  {latex, output_format::latex}}) {
      if (path.empty()) continue;
      atomic_output out(path);
      for (const std::string& spec : rsa_list) {
        render(out.stream(), by_rsa[spec], f);
        out.stream() << "\n";
      }
      out.commit();
    }
  }
  return 0;
}

}  // namespace rayprobe::cli
