#pragma once
/// \file method/report.hpp
/// The minimum test output as a table — one row per scene (and RSA), the paper's columns, an
/// Average row and Min / Max / Variance summaries — rendered by one function as aligned text,
/// Markdown, CSV, JSON or LaTeX.

#include <cmath>
#include <cstdint>
#include <ostream>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "../probe/error.hpp"
#include "detail/json.hpp"
#include "minimum_test_output.hpp"
#include "number.hpp"
#include "performance_model.hpp"
#include "text_table.hpp"

namespace rayprobe {

/// Output formats of every report.
enum class output_format { text, markdown, csv, json, latex };

/// Reads "text", "markdown" (or "md"), "csv", "json", "latex" (or "tex").
inline output_format parse_output_format(std::string_view s) {
  if (s == "text" || s == "txt") return output_format::text;
  if (s == "markdown" || s == "md") return output_format::markdown;
  if (s == "csv") return output_format::csv;
  if (s == "json") return output_format::json;
  if (s == "latex" || s == "tex") return output_format::latex;
  RAYPROBE_THROW(
      usage_error("rayprobe.report", "unknown output format '" + std::string(s) +
                                         "' (expected text, markdown, csv, json or latex)"));
}

/// Rows with a title and the settings a reader needs (TP, hardware, compiler, build).
struct result_table {
  std::string title;
  std::vector<std::pair<std::string, std::string>> settings;
  std::vector<minimum_test_output> rows;
};

/// The performance model (explain_times) of each RSA's rows, by RSA.
using rsa_models = std::vector<std::pair<std::string, scene_model>>;

/// Min, max, mean and sample variance of one column over the rows that have a value.
struct column_summary {
  double min = 0, max = 0, avg = 0, variance = 0;
  std::size_t n = 0;     ///< rows with a value
  std::size_t rows = 0;  ///< rows in all
};

/// The summary of one column.
inline column_summary summarize(const std::vector<minimum_test_output>& rows, const column& col) {
  column_summary s;
  s.rows = rows.size();
  double sum = 0;
  for (const auto& r : rows) {
    const figure& f = r.*(col.member);
    if (!f.has_value()) continue;
    const double v = f.value();
    if (s.n == 0 || v < s.min) s.min = v;
    if (s.n == 0 || v > s.max) s.max = v;
    sum += v;
    ++s.n;
  }
  if (s.n == 0) return s;
  s.avg = sum / static_cast<double>(s.n);
  double ss = 0;
  for (const auto& r : rows) {
    const figure& f = r.*(col.member);
    if (f.has_value()) ss += (f.value() - s.avg) * (f.value() - s.avg);
  }
  s.variance = s.n > 1 ? ss / static_cast<double>(s.n - 1) : 0.0;
  return s;
}

namespace detail {

inline std::string format_value(double v, figure_format f, bool summary) {
  switch (f) {
    case figure_format::count:
      return summary ? number::fixed(v, std::fabs(v - std::round(v)) < 1e-9 ? 0 : 1)
                     : number::fixed(v, 0);
    case figure_format::ratio:
      return number::fixed(v, 2);
    case figure_format::fraction:
      return number::fixed(v, 3);
    case figure_format::seconds:
      return number::significant(v, 3);
  }
  return number::shortest(v);
}

/// Display text of a figure: its value, "undef" or "n/o"; "!" marks a flagged figure.
inline std::string cell(const figure& f, figure_format fmt) {
  std::string s;
  switch (f.state()) {
    case figure_state::value:
      s = format_value(f.value(), fmt, false);
      break;
    case figure_state::undefined:
      s = "undef";
      break;
    case figure_state::not_observable:
      s = "n/o";
      break;
  }
  if (f.flagged()) s += "!";
  return s;
}

/// CSV text of a figure: the exact value, or "undefined" / "not_observable".
inline std::string csv_cell(const figure& f) {
  switch (f.state()) {
    case figure_state::value:
      return number::shortest(f.value());
    case figure_state::undefined:
      return "undefined";
    case figure_state::not_observable:
      return "not_observable";
  }
  return {};
}

inline bool several_rsas(const std::vector<minimum_test_output>& rows) {
  std::set<std::string> s;
  for (const auto& r : rows) s.insert(r.rsa);
  return s.size() > 1;
}

namespace table_parts {

/// The first 16 columns (TMIN_RSA and TAPP only in CSV and JSON).
inline constexpr std::size_t shown = 16;

/// The headers: scene (and RSA when the table has several), the figures; in CSV also each time
/// figure's estimator and spread over the repeats, the flags and the notes of the row.
inline void header(text_table& g, bool by_rsa) {
  const auto& cols = columns();
  g.header.push_back("scene");
  g.latex_header.push_back("scene");
  g.left.push_back(true);
  if (by_rsa) {
    g.header.push_back("RSA");
    g.latex_header.push_back("RSA");
    g.left.push_back(true);
  }
  g.csv_header = {"scene", "rsa"};
  for (std::size_t c = 0; c < cols.size(); ++c) {
    if (c < shown) {
      g.header.push_back(cols[c].header);
      g.latex_header.push_back(cols[c].latex);
      g.left.push_back(false);
    }
    g.csv_header.push_back(cols[c].key);
  }
  // In CSV, after the figures: each time figure's estimator and spread over the repeats, then
  // the flags of the row.
  for (const auto& c : cols)
    if (c.time)
      for (const char* tail : {"_estimator", "_min", "_max", "_cv"})
        g.csv_header.push_back(std::string(c.key) + tail);
  g.csv_header.push_back("flags");
  g.csv_header.push_back("notes");
}

/// One result row; its flagged and missing figures and its notes become footnotes (`marks`), each
/// said once (`seen`).
inline void figure_row(text_table& g, const minimum_test_output& r, bool by_rsa,
                       std::vector<std::string>& marks, std::set<std::string>& seen) {
  const auto& cols = columns();
  std::vector<std::string> row{r.scene};
  if (by_rsa) row.push_back(r.rsa);
  std::vector<std::string> csv{r.scene, r.rsa};
  for (std::size_t c = 0; c < cols.size(); ++c) {
    const figure& f = r.*(cols[c].member);
    if (c < shown) row.push_back(cell(f, cols[c].format));
    csv.push_back(csv_cell(f));
    const std::string who = r.scene + (r.rsa.empty() ? "" : " / " + r.rsa);
    if (f.flagged()) marks.push_back("! " + who + " " + cols[c].key + ": " + f.flag());
    if (c < shown && !f.has_value()) {
      const std::string note = (f.state() == figure_state::undefined ? "undef " : "n/o ") +
                               std::string(cols[c].key) + " (" + who + "): " + f.reason();
      const std::string key = std::string(cols[c].key) + "|" + f.reason() + "|" + r.rsa;
      if (seen.insert(key).second) marks.push_back(note);
    }
  }
  std::string flags;
  for (const auto& c : cols) {
    const figure& f = r.*(c.member);
    if (c.time) {
      const bool spread = f.has_value() && f.has_spread();
      csv.push_back(f.has_value() ? f.estimator() : "");
      csv.push_back(spread ? number::shortest(f.spread_of().min) : "");
      csv.push_back(spread ? number::shortest(f.spread_of().max) : "");
      csv.push_back(spread ? number::shortest(f.spread_of().cv) : "");
    }
    if (f.flagged()) flags += (flags.empty() ? "" : "; ") + std::string(c.key) + ": " + f.flag();
  }
  csv.push_back(flags);
  std::string notes;  // the row's remarks: in CSV a column, in the tables a footnote each
  for (const std::string& n : r.notes) {
    notes += (notes.empty() ? "" : "; ") + n;
    const std::string who = r.scene + (r.rsa.empty() ? "" : " / " + r.rsa);
    if (seen.insert("note|" + n + "|" + r.rsa).second) marks.push_back("note (" + who + "): " + n);
  }
  csv.push_back(notes);
  g.rows.push_back(std::move(row));
  g.csv_rows.push_back(std::move(csv));
}

/// The Average, Min, Max and Variance rows over `rows`, the scene column naming them and the rsa
/// column empty; exact over every figure column in CSV.
inline void summary_rows(text_table& g, const std::vector<minimum_test_output>& rows, bool by_rsa,
                         std::vector<std::string>& marks) {
  const auto& cols = columns();
  const char* names[] = {"Average", "Min", "Max", "Variance"};
  std::vector<column_summary> sums;  // once per column, for the table and the CSV rows
  for (const auto& c : cols) sums.push_back(summarize(rows, c));
  std::vector<std::string> partial;
  for (int k = 0; k < 4; ++k) {
    std::vector<std::string> row{names[k]};
    if (by_rsa) row.push_back("");
    for (std::size_t c = 0; c < shown; ++c) {
      const column_summary& s = sums[c];
      if (s.n == 0) {
        row.push_back("-");
        continue;
      }
      const double v = k == 0 ? s.avg : k == 1 ? s.min : k == 2 ? s.max : s.variance;
      row.push_back(k == 3 ? number::significant(v, 3) : format_value(v, cols[c].format, true));
      if (k == 0 && s.n < s.rows)
        partial.push_back(std::string(cols[c].key) + " " + std::to_string(s.n) + "/" +
                          std::to_string(s.rows));
    }
    if (k == 0) g.rule_before.push_back(g.rows.size());
    g.rows.push_back(std::move(row));
    // CSV: the same summaries over every figure column, exact; the rest of the row empty.
    std::vector<std::string> csv{names[k], ""};
    for (const column_summary& s : sums) {
      const double v = k == 0 ? s.avg : k == 1 ? s.min : k == 2 ? s.max : s.variance;
      csv.push_back(s.n == 0 ? "" : number::shortest(v));
    }
    csv.resize(g.csv_header.size());
    g.csv_rows.push_back(std::move(csv));
  }
  if (!partial.empty()) {
    std::string s = "summaries over the rows with a value:";
    for (const auto& p : partial) s += " " + p;
    marks.push_back(s);
  }
}

}  // namespace table_parts

/// The grid of a result table: the first 16 columns (TMIN_RSA and TAPP only in CSV and JSON).
/// CSV rows carry every figure exactly, each time figure's estimator and spread (min, max, CV
/// over the repeats) and the row's flags; the Average, Min, Max and Variance rows follow with the
/// scene column naming them and the rsa column empty.
inline text_table table_text(const result_table& t) {
  text_table g;
  g.title = t.title;
  g.settings = t.settings;
  const bool by_rsa = several_rsas(t.rows);
  table_parts::header(g, by_rsa);
  std::vector<std::string> marks;  // footnotes for flagged and missing figures
  std::set<std::string> seen;
  for (const auto& r : t.rows) table_parts::figure_row(g, r, by_rsa, marks, seen);
  if (!t.rows.empty()) table_parts::summary_rows(g, t.rows, by_rsa, marks);
  g.footnotes = std::move(marks);
  return g;
}

inline void json_figure(json_writer& w, const char* key, const figure& f, bool time) {
  w.key(key);
  if (f.has_value())
    w.value(f.value());
  else
    w.null();
  const std::string k = key;
  if (!f.has_value()) {
    w.key(k + "_status")
        .value(f.state() == figure_state::undefined ? "undefined" : "not_observable");
    w.key(k + "_reason").value(f.reason());
  }
  if (time && f.has_value()) {
    if (!f.estimator().empty()) w.key(k + "_estimator").value(f.estimator());
    if (f.has_spread()) {
      const auto& s = f.spread_of();
      w.key(k + "_spread").begin_object();
      w.key("min").value(s.min).key("max").value(s.max).key("cv").value(s.cv).key("repeats").value(
          s.repeats);
      if (!f.samples().empty()) {
        w.key("samples").begin_array();
        for (double v : f.samples()) w.value(v);
        w.end_array();
      }
      w.end_object();
    }
  }
  if (f.flagged()) w.key(k + "_flag").value(f.flag());
}

inline void json_row(json_writer& w, const minimum_test_output& r) {
  w.begin_object();
  w.key("scene").value(r.scene);
  w.key("rsa").value(r.rsa);
  for (const auto& c : columns()) json_figure(w, c.key, r.*(c.member), c.time);
  if (r.invariants || !r.events.empty()) {
    w.key("invariants").begin_object();
    if (r.invariants)
      for (auto k : all_query_kinds) {
        if (k == query_kind::other && r.invariants->issued(k) == 0) continue;
        w.key(name(k)).begin_object();
        w.key("issued").value(r.invariants->issued(k)).key("hit").value(r.invariants->hits(k));
        w.end_object();
      }
    for (const auto& [k, v] : r.events) w.key(k).value(v);
    w.end_object();
  }
  if (!r.notes.empty()) {
    w.key("notes").begin_array();
    for (const auto& n : r.notes) w.value(n);
    w.end_array();
  }
  if (!r.own_samples.empty()) {  // this RSA's own replays, where the row's are pooled
    w.key("own_samples").begin_object();
    for (const auto& [k, v] : r.own_samples) {
      w.key(k).begin_array();
      for (double x : v) w.value(x);
      w.end_array();
    }
    w.end_object();
  }
  w.end_object();
}

inline void json_models(json_writer& w, const rsa_models& models) {
  w.key("performance_model").begin_array();
  for (const auto& [rsa, m] : models) {
    w.begin_object();
    w.key("rsa").value(rsa);
    if (!m.valid()) {
      w.key("why_not").value(m.why_not).end_object();
      continue;
    }
    w.key("measured_tests").value(m.measured_tests);
    w.key("terms").begin_array();
    for (model_term k : m.terms) w.value(name(k));
    w.end_array();
    w.key("costs").begin_array();
    for (double c : m.costs) w.value(c);
    w.end_array();
    w.key("rms_error").value(m.rms_error).key("max_abs_error").value(m.max_abs_error);
    w.key("noise").value(m.noise);
    w.key("scenes").begin_array();
    for (const scene_prediction& p : m.scenes)
      w.begin_object()
          .key("scene")
          .value(p.scene)
          .key("measured")
          .value(p.measured)
          .key("predicted")
          .value(p.predicted)
          .key("tests")
          .value(p.tests)
          .key("error")
          .value(p.error)
          .key("tr_error")
          .value(p.tr_error)
          .key("tests_uncertain")
          .value(p.tests_uncertain)
          .end_object();
    w.end_array();
    w.key("tried").begin_array();
    for (const auto& [terms, e] : m.tried)
      w.begin_object().key("terms").value(terms).key("rms_error").value(e).end_object();
    w.end_array();
    w.end_object();
  }
  w.end_array();
}

inline void render_json(const result_table& t, std::ostream& out, const rsa_models& models = {}) {
  json_writer w(out);
  w.begin_object();
  w.key("title").value(t.title);
  w.key("settings").begin_object();
  for (const auto& [k, v] : t.settings) w.key(k).value(v);
  w.end_object();
  w.key("rows").begin_array();
  for (const auto& r : t.rows) json_row(w, r);
  w.end_array();
  w.key("summary").begin_object();
  for (const auto& c : columns()) {
    const column_summary s = summarize(t.rows, c);
    w.key(c.key).begin_object();
    w.key("n").value(static_cast<std::uint64_t>(s.n));
    if (s.n)
      w.key("min")
          .value(s.min)
          .key("max")
          .value(s.max)
          .key("avg")
          .value(s.avg)
          .key("variance")
          .value(s.variance);
    w.end_object();
  }
  w.end_object();
  if (!models.empty()) json_models(w, models);
  w.end_object();
  w.finish();
}

inline void render_table(const text_table& g, output_format f, std::ostream& out) {
  switch (f) {
    case output_format::text:
      render_text(g, out);
      break;
    case output_format::markdown:
      render_markdown(g, out);
      break;
    case output_format::csv:
      render_csv(g, out);
      break;
    case output_format::latex:
      render_latex(g, out);
      break;
    case output_format::json:
      break;  // structured: rendered from the model, not from a grid
  }
}

}  // namespace detail

/// Writes the table in the given format; JSON also holds the RSAs' performance models, when
/// given, under "performance_model".
inline void render(std::ostream& out, const result_table& t, output_format f,
                   const rsa_models& models = {}) {
  if (f == output_format::json)
    detail::render_json(t, out, models);
  else
    detail::render_table(detail::table_text(t), f, out);
}

/// The table in the given format, as a string.
inline std::string render(const result_table& t, output_format f) {
  std::ostringstream s;
  render(s, t, f);
  return s.str();
}

}  // namespace rayprobe
