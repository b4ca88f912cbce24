#pragma once
/// \file method/compare.hpp
/// Comparison of two RSAs on the same scene and testing procedure (docs/method.md §7): memory, use
/// of hierarchy and of empty space, build, speed, where the time goes and structural efficiency,
/// side by side with the ratio A / B.

#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "minimum_test_output.hpp"
#include "number.hpp"
#include "report.hpp"

namespace rayprobe {

/// One measure of the comparison: its value for A and B and the ratio A / B.
struct comparison_entry {
  std::string key;    ///< e.g. "TR-TAPP"
  std::string label;  ///< e.g. "speed: TR - TAPP [s]"
  figure a, b, ratio;
};

/// The §7 comparison of row A against row B.
struct comparison {
  std::string scene;
  std::string a, b;  ///< the RSAs
  std::vector<comparison_entry> entries;
};

namespace detail {

/// Combines two figures: a missing input makes the result missing, with the input's reason.
template <class Op>
figure combine(const figure& x, const figure& y, Op op, const char* what) {
  for (const figure* f : {&x, &y})
    if (!f->has_value()) {
      return f->state() == figure_state::not_observable ? figure::not_observable(f->reason())
                                                        : figure::undefined(f->reason());
    }
  const double d = op(x.value(), y.value());
  if (!std::isfinite(d)) return figure::undefined(std::string(what) + ": division by zero");
  return figure::of(d);
}

inline figure ratio_of(const figure& x, const figure& y, const char* what) {
  return combine(
      x, y, [](double p, double q) { return p / q; }, what);
}

}  // namespace detail

/// Compares row a with row b (same scene and testing procedure).
inline comparison compare(const minimum_test_output& a, const minimum_test_output& b) {
  using detail::combine;
  using detail::ratio_of;
  comparison c;
  c.scene = a.scene == b.scene ? a.scene : a.scene + " vs " + b.scene;
  c.a = a.rsa;
  c.b = b.rsa;
  auto add = [&](const char* key, const char* label, auto of) {
    comparison_entry e{key, label, of(a), of(b), {}};
    e.ratio = ratio_of(e.a, e.b, key);
    c.entries.push_back(std::move(e));
  };
  auto plus = [](double p, double q) { return p + q; };
  auto minus = [](double p, double q) { return p - q; };
  auto times = [](double p, double q) { return p * q; };
  add("NG+NE", "memory: NG + NE",
      [&](const auto& r) { return combine(r.NG, r.NE, plus, "NG+NE"); });
  add("NG/NE", "use of hierarchy: NG / NE",
      [&](const auto& r) { return ratio_of(r.NG, r.NE, "NG/NE"); });
  add("NEE/NE", "use of empty space: NEE / NE",
      [&](const auto& r) { return ratio_of(r.NEE, r.NE, "NEE/NE"); });
  add("TB", "build: TB [s]", [](const auto& r) { return r.TB; });
  add("TB/TMIN_RSA", "build across platforms: TB / TMIN_RSA",
      [&](const auto& r) { return ratio_of(r.TB, r.TMIN_RSA, "TB/TMIN_RSA"); });
  add("TR-TAPP", "speed: TR - TAPP [s]",
      [&](const auto& r) { return combine(r.TR, r.TAPP, minus, "TR-TAPP"); });
  add("YRUN", "speed across platforms: YRUN", [](const auto& r) { return r.YRUN; });
  add("YRAT", "share of intersection tests: YRAT", [](const auto& r) { return r.YRAT; });
  add("YRUN*YRAT", "intersection-test share: YRUN * YRAT",
      [&](const auto& r) { return combine(r.YRUN, r.YRAT, times, "YRUN*YRAT"); });
  add("YRUN*(1-YRAT)", "traversal share: YRUN * (1 - YRAT)", [&](const auto& r) {
    return combine(
        r.YRUN, r.YRAT, [](double p, double q) { return p * (1 - q); }, "YRUN*(1-YRAT)");
  });
  add("rITM", "intersection tests per hit: rITM", [](const auto& r) { return r.rITM; });
  add("NTS", "steps per query: N̄TS", [](const auto& r) { return r.NTS; });
  add("NEETS/NETS", "empty-space traversal: N̄EETS / N̄ETS",
      [&](const auto& r) { return ratio_of(r.NEETS, r.NETS, "NEETS/NETS"); });
  return c;
}

namespace detail {

inline std::string comparison_cell(const figure& f) {
  switch (f.state()) {
    case figure_state::value:
      return number::significant(f.value(), 4);
    case figure_state::undefined:
      return "undef";
    case figure_state::not_observable:
      return "n/o";
  }
  return {};
}

inline text_table comparison_text(const std::vector<comparison>& cs, const std::string& title) {
  text_table g;
  g.title = title;
  g.header = {"scene", "measure", "A", "B", "A/B"};
  g.latex_header = {"scene", "measure", "A", "B", "A/B"};
  g.csv_header = {"scene", "a", "b", "key", "a_value", "b_value", "ratio"};
  g.left = {true, true, false, false, false};
  for (const auto& c : cs) {
    if (!g.rows.empty()) g.rule_before.push_back(g.rows.size());
    g.footnotes.push_back(c.scene + ": A = " + c.a + ", B = " + c.b);
    for (const auto& e : c.entries) {
      g.rows.push_back(
          {c.scene, e.label, comparison_cell(e.a), comparison_cell(e.b), comparison_cell(e.ratio)});
      g.csv_rows.push_back(
          {c.scene, c.a, c.b, e.key, csv_cell(e.a), csv_cell(e.b), csv_cell(e.ratio)});
    }
  }
  return g;
}

inline void render_comparison_json(const std::vector<comparison>& cs, const std::string& title,
                                   std::ostream& out) {
  json_writer w(out);
  w.begin_object();
  w.key("title").value(title);
  w.key("comparisons").begin_array();
  for (const auto& c : cs) {
    w.begin_object();
    w.key("scene").value(c.scene).key("a").value(c.a).key("b").value(c.b);
    w.key("entries").begin_array();
    for (const auto& e : c.entries) {
      w.begin_object();
      w.key("key").value(e.key);
      json_figure(w, "a", e.a, false);
      json_figure(w, "b", e.b, false);
      json_figure(w, "ratio", e.ratio, false);
      w.end_object();
    }
    w.end_array();
    w.end_object();
  }
  w.end_array();
  w.end_object();
  w.finish();
}

}  // namespace detail

/// Writes comparisons in the given format.
inline void render(std::ostream& out, const std::vector<comparison>& cs, output_format f,
                   const std::string& title = "Comparison of two RSAs (docs/method.md §7)") {
  if (f == output_format::json)
    detail::render_comparison_json(cs, title, out);
  else
    detail::render_table(detail::comparison_text(cs, title), f, out);
}

/// Comparisons in the given format, as a string.
inline std::string render(const std::vector<comparison>& cs, output_format f,
                          const std::string& title = "Comparison of two RSAs (docs/method.md §7)") {
  std::ostringstream s;
  render(s, cs, f, title);
  return s.str();
}

}  // namespace rayprobe
