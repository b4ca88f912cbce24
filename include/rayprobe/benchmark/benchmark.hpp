#pragma once
/// \file benchmark/benchmark.hpp
/// The minimum test output as Google Benchmark benchmarks: a (scene × RSA × setting) matrix
/// registered one benchmark per cell, each running the experiment protocol once and carrying the
/// row's S, D and Y figures as counters; and the converter of a `--benchmark_out` JSON file back
/// to rows, for report.hpp's renderers. Core layer + Google Benchmark (1.7.1 or later): the cells
/// are the user's callables, this header knows no scene format and no RSA.
///
/// A cell's benchmark runs one iteration (the protocol has its own repeats) with manual time set
/// to the row's TR, so Google Benchmark's time column is TR. Counters are named by the figures'
/// keys (N, NG, NE, NEE, NER, rITM, NTS, NETS, NEETS, TB, TR, YAPP, YRAT, YRUN, NRAYS, rSI,
/// TMIN_RSA, TAPP; seconds for times): counts are plain counters, per-query averages, ratios and
/// times are averaged over iterations. A figure without a value has no counter; the label says
/// why (detail/benchmark_label.hpp), with flags, estimators, spreads and the exact counts. The
/// one rate, `rays/s` = NRAYS / TR, is computed here rather than by Google Benchmark, whose rates
/// divide by summed CPU time in multi-threaded runs.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "../method/minimum_test_output.hpp"
#include "../method/number.hpp"
#include "../method/protocol.hpp"
#include "../method/report.hpp"
#include "../probe/error.hpp"
#include "detail/json_reader.hpp"
#include "detail/label.hpp"

namespace rayprobe::gbench {

/// One cell of a matrix: a scene, an RSA, and one of its settings (empty: the RSA's defaults).
struct cell {
  std::string scene;
  std::string rsa;
  std::string setting;
  /// The RSA with its setting, "rsa" or "rsa:setting".
  std::string spec() const { return setting.empty() ? rsa : rsa + ":" + setting; }
};

/// An RSA and the settings to measure it at.
struct rsa_entry {
  std::string rsa;
  std::vector<std::string> settings{""};
};

/// The scenes × RSAs × settings to measure.
struct matrix {
  std::vector<std::string> scenes;
  std::vector<rsa_entry> rsas;

  /// Every cell, scene-major, then RSA, then setting.
  std::vector<cell> cells() const {
    std::vector<cell> c;
    for (const auto& s : scenes)
      for (const auto& r : rsas)
        for (const auto& set : r.settings) c.push_back({s, r.rsa, set});
    return c;
  }
};

/// How cells are registered.
struct registration {
  std::string family = "rayprobe";                         ///< first part of every name
  ::benchmark::TimeUnit unit = ::benchmark::kMillisecond;  ///< unit of the TR column
};

/// A cell's benchmark name: family/scene/spec, e.g. "rayprobe/tetra:2/grid:D=1".
inline std::string benchmark_name(const registration& r, const cell& c) {
  return r.family + "/" + c.scene + "/" + c.spec();
}

/// Produces a cell's row (e.g. by run_experiment or a testbed's experiment).
using row_function = std::function<minimum_test_output(const cell&)>;
/// Produces a cell's experiment, which the benchmark runs with run_experiment.
using experiment_function = std::function<experiment(const cell&)>;

/// Whether a column's counter is a plain count (N, NG, NE, NEE, NER, NRAYS) rather than an
/// average.
inline bool is_count(const column& c) { return c.format == figure_format::count; }

/// The counters of a row: one per figure with a value, and `rays/s`.
inline ::benchmark::UserCounters counters(const minimum_test_output& row) {
  ::benchmark::UserCounters u;
  for (const column& c : columns()) {
    const figure& f = row.*(c.member);
    if (!f.has_value() || !std::isfinite(f.value())) continue;
    u[c.key] = ::benchmark::Counter(f.value(), is_count(c) ? ::benchmark::Counter::kDefaults
                                                           : ::benchmark::Counter::kAvgIterations);
  }
  if (row.NRAYS.has_value() && row.TR.has_value() && row.TR.value() > 0)
    u["rays/s"] = ::benchmark::Counter(row.NRAYS.value() / row.TR.value(),
                                       ::benchmark::Counter::kAvgIterations);
  return u;
}

/// The label of a row: what the counters cannot carry (detail/benchmark_label.hpp); `spec`, the
/// cell's RSA spec as registered, when given.
inline std::string label(const minimum_test_output& row, const std::string& spec = "") {
  using rayprobe::detail::label_escape;
  std::vector<std::string> items{std::string(rayprobe::detail::label_magic),
                                 "scene " + label_escape(row.scene),
                                 "rsa " + label_escape(row.rsa)};
  if (!spec.empty()) items.push_back("spec " + label_escape(spec));
  for (const column& c : columns()) {
    const figure& f = row.*(c.member);
    const std::string k = c.key;
    if (f.state() == figure_state::undefined)
      items.push_back("undef " + k + " " + label_escape(f.reason()));
    if (f.state() == figure_state::not_observable)
      items.push_back("n/o " + k + " " + label_escape(f.reason()));
    if (f.has_value() && !std::isfinite(f.value()))
      items.push_back("undef " + k + " " +
                      label_escape("not finite: " + rayprobe::number::shortest(f.value())));
    if (!f.estimator().empty()) items.push_back("est " + k + " " + label_escape(f.estimator()));
    if (f.has_spread()) {
      const spread& s = f.spread_of();
      items.push_back("spread " + k + " " + rayprobe::number::shortest(s.min) + " " +
                      rayprobe::number::shortest(s.max) + " " + rayprobe::number::shortest(s.cv) +
                      " " + std::to_string(s.repeats));
    }
    if (f.flagged()) items.push_back("flag " + k + " " + label_escape(f.flag()));
  }
  if (row.invariants) {
    std::string s;
    for (std::size_t i = 0; i < counter_count; ++i) {
      const std::uint64_t v = (*row.invariants)[static_cast<counter>(i)];
      if (v)
        s += (s.empty() ? "" : ",") + std::string(name(static_cast<counter>(i))) + "=" +
             std::to_string(v);
    }
    items.push_back("counts " + s);
  }
  for (const auto& [k, v] : row.events)
    items.push_back("event " + label_escape(k) + " " + std::to_string(v));
  for (const auto& n : row.notes) items.push_back("note " + label_escape(n));
  std::string out;
  for (const auto& i : items)
    out += (out.empty() ? "" : std::string(rayprobe::detail::label_separator)) + i;
  return out;
}

/// Puts a row's counters and label (with the cell's spec, when given) on a running benchmark.
inline void set_counters(::benchmark::State& state, const minimum_test_output& row,
                         const std::string& spec = "") {
  for (auto& [k, c] : counters(row)) state.counters[k] = c;
  state.SetLabel(label(row, spec));
}

namespace detail {

/// Runs fn for one cell; on an exception, marks the benchmark failed with its message.
template <class Fn>
bool produce_row(const Fn& fn, const cell& c, minimum_test_output& row, ::benchmark::State& state) {
#if RAYPROBE_HAS_EXCEPTIONS
  try {
    row = fn(c);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return false;
  } catch (...) {
    state.SkipWithError("the row function threw an exception that is not a std::exception");
    return false;
  }
#else
  (void)state;
  row = fn(c);
#endif
  return true;
}

inline ::benchmark::internal::Benchmark* register_cell(const registration& reg, const cell& c,
                                                       row_function fn) {
  const std::string name = benchmark_name(reg, c);
  auto body = [fn = std::move(fn), c](::benchmark::State& state) {
    minimum_test_output row;
    bool ok = false;
    for (auto _ : state) {
      const auto t0 = std::chrono::steady_clock::now();
      if (!produce_row(fn, c, row, state)) break;
      ok = true;
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      state.SetIterationTime(row.TR.has_value() && row.TR.value() > 0 ? row.TR.value() : wall);
    }
    if (ok) set_counters(state, row, c.spec());
  };
  return ::benchmark::RegisterBenchmark(name.c_str(), body)
      ->Iterations(1)
      ->UseManualTime()
      ->Unit(reg.unit);
}

}  // namespace detail

/// Registers one benchmark per cell of m; each runs fn once and carries its row. Returns the
/// benchmarks in cell order (to add e.g. Repetitions).
inline std::vector<::benchmark::internal::Benchmark*> register_matrix(
    const matrix& m, row_function fn, const registration& reg = {}) {
  if (!fn)
    RAYPROBE_THROW(usage_error("rayprobe.benchmark", "register_matrix needs a row function"));
  std::vector<::benchmark::internal::Benchmark*> out;
  for (const cell& c : m.cells()) out.push_back(detail::register_cell(reg, c, fn));
  return out;
}

/// Registers one benchmark per cell of m; each runs fn's experiment through run_experiment(e, p),
/// which pairs every timed run with a replay of the ideal RSA for the Y ratios.
inline std::vector<::benchmark::internal::Benchmark*> register_experiments(
    const matrix& m, experiment_function fn, protocol_settings p = {},
    const registration& reg = {}) {
  if (!fn)
    RAYPROBE_THROW(
        usage_error("rayprobe.benchmark", "register_experiments needs an experiment function"));
  return register_matrix(
      m, [fn = std::move(fn), p = std::move(p)](const cell& c) { return run_experiment(fn(c), p); },
      reg);
}

/// The console line's label of a matrix benchmark: the keys of flagged (!), undefined and not
/// observable figures, e.g. "! TR YRUN; undef rITM" (the full label goes to the JSON file).
inline std::string short_label(std::string_view full) {
  const auto items = rayprobe::detail::label_items(full);
  if (items.empty() || items.front() != rayprobe::detail::label_magic) return std::string(full);
  std::string flagged, undef, no;
  for (std::size_t i = 1; i < items.size(); ++i) {
    std::string_view tag, rest, key, text;
    rayprobe::detail::split_word(items[i], tag, rest);
    rayprobe::detail::split_word(rest, key, text);
    const bool extra = std::any_of(columns().begin(), columns().end(),
                                   [&](const column& c) { return c.extra && key == c.key; });
    if (extra && tag != "flag") continue;  // not one of the minimum test output's figures
    if (tag == "flag")
      flagged += " " + std::string(key);
    else if (tag == "undef")
      undef += " " + std::string(key);
    else if (tag == "n/o")
      no += " " + std::string(key);
  }
  std::string s;
  if (!flagged.empty()) s += "!" + flagged;
  if (!undef.empty()) s += (s.empty() ? "" : "; ") + std::string("undef") + undef;
  if (!no.empty()) s += (s.empty() ? "" : "; ") + std::string("n/o") + no;
  return s;
}

/// Google Benchmark's console reporter, printing a matrix benchmark's short_label instead of the
/// full one; counters in columns.
class console_reporter : public ::benchmark::ConsoleReporter {
 public:
  explicit console_reporter(OutputOptions o = OO_Tabular) : ::benchmark::ConsoleReporter(o) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    std::vector<Run> shown = runs;
    for (Run& r : shown) r.report_label = short_label(r.report_label);
    ::benchmark::ConsoleReporter::ReportRuns(shown);
  }
};

// ---- from Google Benchmark's JSON back to rows -------------------------------------------------

/// What a `--benchmark_out` file converts to.
struct conversion {
  result_table table;                ///< one row per matrix benchmark (repetitions merged)
  std::vector<std::string> specs;    ///< per row: the cell's RSA spec as registered (or empty)
  std::vector<std::string> failed;   ///< "name: message" of every benchmark that failed
  std::vector<std::string> ignored;  ///< names of benchmarks that are not matrix cells
};

namespace detail {

using rayprobe::detail::describe;
using rayprobe::detail::member_of;
using json = nlohmann::ordered_json;
using rayprobe::detail::label_items;
using rayprobe::detail::label_magic;
using rayprobe::detail::label_unescape;
using rayprobe::detail::split_word;
using rayprobe::number::shortest;

class json_converter {
 public:
  json_converter(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& what) const {
    RAYPROBE_THROW(parse_error("rayprobe.benchmark", what, location{file_, 0, 0, 0, false}));
  }
  const json& member(const json& obj, std::string_view key, json::value_t k,
                     const std::string& where) const {
    const json* v = member_of(obj, key);
    if (!v) fail(where + ": expected a member \"" + std::string(key) + "\"");
    if (v->type() != k)
      fail(where + ": \"" + std::string(key) + "\" must be " + describe(json(k)) + ", found " +
           describe(*v));
    return *v;
  }
  static const std::string& text_of(const json& v) { return v.get_ref<const std::string&>(); }

  static std::string context_text(const json& v) {
    if (v.is_string()) return text_of(v);
    if (v.is_number()) return number::shortest(v.get<double>());
    if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
    if (v.is_array()) {
      std::string s;
      for (const json& i : v)
        if (i.is_number() || i.is_string()) s += (s.empty() ? "" : " ") + context_text(i);
      return s;
    }
    return {};
  }

  void settings(const json& ctx, result_table& t) const {
    const json* cpus = member_of(ctx, "num_cpus");
    const json* mhz = member_of(ctx, "mhz_per_cpu");
    for (const auto& m : ctx.items()) {
      const std::string& k = m.key();
      const json& v = m.value();
      if (k == "num_cpus" || k == "mhz_per_cpu" || k == "caches") continue;
      std::string key = k;
      std::string text = context_text(v);
      if (k == "host_name")
        key = "host";
      else if (k == "library_build_type")
        key = "Google Benchmark library build";
      else if (k == "load_avg")
        key = "load average";
      else if (k == "cpu_scaling_enabled") {
        key = "CPU frequency scaling";
        text = v.is_boolean() && v.get<bool>() ? "enabled (times are noisy)" : "disabled";
      }
      if (!text.empty()) t.settings.emplace_back(key, text);
    }
    if (cpus && cpus->is_number()) {
      std::string s = number::shortest(cpus->get<double>()) + " CPUs";
      if (mhz && mhz->is_number()) s += " at " + number::shortest(mhz->get<double>()) + " MHz";
      t.settings.emplace_back("CPUs (Google Benchmark)", s);
    }
  }

  /// The row of one matrix benchmark.
  minimum_test_output row(const json& b, const std::string& bname, const std::string& lab,
                          std::string& spec) const {
    const std::string where = "benchmark '" + bname + "'";
    minimum_test_output r;
    struct extra {
      std::string undef, no, est, flag;
      bool has_undef = false, has_no = false, has_spread = false;
      spread sp;
    };
    std::map<std::string, extra> x;
    std::set<std::string> keys;
    for (const column& c : columns()) keys.insert(c.key);
    auto key_of = [&](std::string_view word, const std::string& item) {
      const std::string k(word);
      if (!keys.count(k))
        fail(where + ": label item '" + item +
             "' names no figure (expected one of N, NG, ... TAPP)");
      return k;
    };
    const auto items = label_items(lab);
    bool have_scene = false, have_rsa = false;
    for (std::size_t i = 1; i < items.size(); ++i) {
      const std::string item(items[i]);
      std::string_view tag, rest, word, text;
      split_word(items[i], tag, rest);
      std::string un;
      auto unescape = [&](std::string_view s) {
        if (!label_unescape(s, un)) fail(where + ": bad '%' escape in label item '" + item + "'");
        return un;
      };
      if (tag == "scene") {
        r.scene = unescape(rest);
        have_scene = true;
      } else if (tag == "rsa") {
        r.rsa = unescape(rest);
        have_rsa = true;
      } else if (tag == "spec") {
        spec = unescape(rest);
      } else if (tag == "undef" || tag == "n/o" || tag == "est" || tag == "flag") {
        split_word(rest, word, text);
        extra& e = x[key_of(word, item)];
        const std::string t = unescape(text);
        if (tag == "undef")
          e.undef = t, e.has_undef = true;
        else if (tag == "n/o")
          e.no = t, e.has_no = true;
        else if (tag == "est")
          e.est = t;
        else
          e.flag = t;
      } else if (tag == "spread") {
        split_word(rest, word, text);
        extra& e = x[key_of(word, item)];
        double v[4];
        for (int k = 0; k < 4; ++k) {
          std::string_view num;
          split_word(text, num, text);
          const auto res = std::from_chars(num.data(), num.data() + num.size(), v[k]);
          if (num.empty() || res.ec != std::errc() || res.ptr != num.data() + num.size())
            fail(where + ": label item '" + item + "': expected min, max, cv and repeats");
        }
        if (!text.empty())
          fail(where + ": label item '" + item + "': expected min, max, cv and repeats");
        e.sp = spread{v[0], v[1], v[2], static_cast<int>(v[3])};
        e.has_spread = true;
      } else if (tag == "counts") {
        counts c;
        std::string_view list = rest;
        while (!list.empty()) {
          const std::size_t comma = list.find(',');
          const std::string_view kv = list.substr(0, comma);
          list = comma == std::string_view::npos ? std::string_view{} : list.substr(comma + 1);
          const std::size_t eq = kv.find('=');
          bool known = false;
          for (std::size_t k = 0; eq != std::string_view::npos && k < counter_count; ++k)
            if (kv.substr(0, eq) == name(static_cast<counter>(k))) {
              std::uint64_t n = 0;
              const auto res = std::from_chars(kv.data() + eq + 1, kv.data() + kv.size(), n);
              if (res.ec != std::errc() || res.ptr != kv.data() + kv.size())
                fail(where + ": label counts: expected a count after '" +
                     std::string(kv.substr(0, eq + 1)) + "'");
              c[static_cast<counter>(k)] = n;
              known = true;
            }
          if (!known)
            fail(where + ": label counts: '" + std::string(kv) + "' is not counter=count");
        }
        r.invariants = c;
      } else if (tag == "event") {
        split_word(rest, word, text);
        std::uint64_t n = 0;
        const auto res = std::from_chars(text.data(), text.data() + text.size(), n);
        if (text.empty() || res.ec != std::errc() || res.ptr != text.data() + text.size())
          fail(where + ": label item '" + item + "': expected a name and a count");
        r.events[unescape(word)] = n;
      } else if (tag == "note") {
        r.notes.push_back(unescape(rest));
      } else {
        fail(where + ": unknown label item '" + item + "'");
      }
    }
    if (!have_scene || !have_rsa) fail(where + ": the label names no scene or no RSA");
    for (const column& c : columns()) {
      figure& f = r.*(c.member);
      const auto it = x.find(c.key);
      const extra e = it == x.end() ? extra{} : it->second;
      const json* v = member_of(b, c.key);
      if (e.has_undef) {
        f = figure::undefined(e.undef);
      } else if (e.has_no) {
        f = figure::not_observable(e.no);
      } else if (!v && c.extra) {
        f = figure::undefined("not in the file");
      } else if (!v) {
        fail(where + ": figure " + std::string(c.key) +
             " has neither a counter nor a reason in the label");
      } else if (!v->is_number() || !std::isfinite(v->get<double>())) {
        fail(where + ": counter " + std::string(c.key) + " must be a finite number");
      } else {
        f = figure::of(v->get<double>());
        if (!e.est.empty()) f.with_estimator(e.est);
        if (e.has_spread) f.with_spread(e.sp);
      }
      if (!e.flag.empty()) f.with_flag(e.flag);
    }
    return r;
  }

  /// Merges rows of the repetitions of one benchmark: counts must agree; time figures become the
  /// median of the repetitions, with their spread.
  minimum_test_output merge(const std::vector<minimum_test_output>& reps,
                            const std::string& bname) const {
    minimum_test_output r = reps.front();
    for (const column& c : columns()) {
      figure& f = r.*(c.member);
      if (!c.time) {
        for (const auto& o : reps) {
          const figure& g = o.*(c.member);
          if (g.state() != f.state() || (f.has_value() && g.value() != f.value()))
            fail("benchmark '" + bname + "': " + c.key + " differs between repetitions (" +
                 report_cell(f) + " and " + report_cell(g) + "): the runs are not deterministic");
        }
        continue;
      }
      std::vector<double> v;
      std::set<std::string> flags;
      for (const auto& o : reps) {
        const figure& g = o.*(c.member);
        if (g.has_value()) v.push_back(g.value());
        if (g.flagged()) flags.insert(g.flag());
      }
      if (v.size() == reps.size())
        f = figure::of_samples(v, f.estimator());
      else if (!v.empty())
        f = figure::undefined("no value in " + std::to_string(reps.size() - v.size()) + " of " +
                              std::to_string(reps.size()) + " repetitions");
      for (const auto& fl : flags) f.with_flag(fl);
    }
    r.notes.push_back("time figures: medians of " + std::to_string(reps.size()) +
                      " Google Benchmark repetitions (spread over them)");
    return r;
  }
  static std::string report_cell(const figure& f) {
    if (f.has_value()) return number::shortest(f.value());
    return f.state() == figure_state::undefined ? "undef" : "n/o";
  }

  conversion convert(const json& doc) const {
    conversion out;
    if (!doc.is_object())
      fail("expected a Google Benchmark JSON object, found " + std::string(describe(doc)));
    const json& benches = member(doc, "benchmarks", json::value_t::array, "the document");
    out.table.title = "Minimum test output (Google Benchmark)";
    if (const json* ctx = member_of(doc, "context")) {
      if (!ctx->is_object()) fail("\"context\" must be an object");
      settings(*ctx, out.table);
    }
    std::vector<std::string> order;
    std::map<std::string, std::vector<minimum_test_output>> groups;
    std::map<std::string, std::string> specs;
    std::size_t index = 0;
    for (const json& b : benches) {
      const std::string at = "benchmarks[" + std::to_string(index++) + "]";
      if (!b.is_object())
        fail(at + ": a benchmark must be an object, found " + std::string(describe(b)));
      const std::string bname =
          text_of(member(b, "name", json::value_t::string, "a benchmark (" + at + ")"));
      const std::string where = "benchmark '" + bname + "'";
      if (const json* e = member_of(b, "error_occurred"); e && e->is_boolean() && e->get<bool>()) {
        const json* m = member_of(b, "error_message");
        out.failed.push_back(bname + ": " + (m && m->is_string() ? text_of(*m) : "failed"));
        continue;
      }
      if (const json* t = member_of(b, "run_type")) {
        if (!t->is_string()) fail(where + ": \"run_type\" must be a string");
        if (text_of(*t) != "iteration") continue;  // aggregates of repetitions
      }
      const json* lab = member_of(b, "label");
      if (!lab || !lab->is_string() || label_items(text_of(*lab)).front() != label_magic) {
        out.ignored.push_back(bname);
        continue;
      }
      std::string run = bname;
      if (const json* rn = member_of(b, "run_name"); rn && rn->is_string()) run = text_of(*rn);
      if (!groups.count(run)) order.push_back(run);
      std::string spec;
      groups[run].push_back(row(b, bname, text_of(*lab), spec));
      specs[run] = spec;
    }
    if (order.empty())
      fail("no benchmark of a rayprobe matrix in the file (expected labels starting '" +
           std::string(label_magic) + "'" +
           (out.failed.empty() ? std::string() : "; failed: " + out.failed.front()) + ")");
    for (const auto& run : order) {
      const auto& reps = groups[run];
      out.table.rows.push_back(reps.size() == 1 ? reps.front() : merge(reps, run));
      out.specs.push_back(specs[run]);
    }
    return out;
  }

 private:
  std::string file_;
};

}  // namespace detail

/// Converts the text of a `--benchmark_out` JSON file (file names it in errors): parse_error naming
/// the file and, for malformed JSON, the line and column, or the benchmark whose figures cannot be
/// read back.
inline conversion from_benchmark_json(std::string_view text, const std::string& file = "") {
  const nlohmann::ordered_json doc = rayprobe::detail::parse_json(text, file, "rayprobe.benchmark");
  return detail::json_converter(file).convert(doc);
}

/// Reads and converts a `--benchmark_out` JSON file; io_error when it cannot be read.
inline conversion read_benchmark_json(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) RAYPROBE_THROW(io_error("rayprobe.benchmark", "cannot open " + path));
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) RAYPROBE_THROW(io_error("rayprobe.benchmark", "cannot read " + path));
  return from_benchmark_json(s.str(), path);
}

}  // namespace rayprobe::gbench
