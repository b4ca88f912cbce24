#pragma once
/// \file method/minimum_test_output.hpp
/// The result model: one row of the minimum test output (N, NRAYS, rSI, the 13 figures, TMIN_RSA
/// and TAPP) and its computation from what a run observed (docs/method.md §2).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "../probe/census.hpp"
#include "../probe/counters.hpp"
#include "figure.hpp"
#include "number.hpp"

namespace rayprobe {

/// One row: a scene measured with an RSA under a testing procedure.
struct minimum_test_output {
  std::string scene;  ///< e.g. "tetra:6"
  std::string rsa;    ///< e.g. "kdtree:ci=1,ct=1"
  figure N, NRAYS, rSI;
  figure NG, NE, NEE, NER;          // S
  figure rITM, NTS, NETS, NEETS;    // D
  figure TB, TR, YAPP, YRAT, YRUN;  // Y
  figure TMIN_RSA, TAPP;            // carried implicitly by the paper's table
  /// Wall-clock time of the timed runs: the parallel speed of a run on several threads. Not on
  /// the row's time base (the work of the execution phase), so in no ratio.
  figure TR_wall;
  std::optional<counts> invariants;             ///< counts by query kind, when known
  std::map<std::string, std::uint64_t> events;  ///< testing-procedure events, e.g. "tir"
  std::vector<std::string> notes;               ///< remarks that belong with the row
  /// This RSA's own replay samples where TR_MIN and TMIN_RSA are pooled
  /// (observations::own_samples).
  std::map<std::string, std::vector<double>> own_samples;
};

/// How a figure is printed.
enum class figure_format : unsigned char { count, ratio, fraction, seconds };

/// A column of the table: its JSON/CSV key, plain and LaTeX headers, format, and member.
struct column {
  const char* key;
  const char* header;
  const char* latex;
  figure_format format;
  figure minimum_test_output::*member;
  bool time;  ///< a time figure (or derived from times): carries estimator and spread
  /// Beside the minimum test output, not one of its figures (TR_wall): absent from older files,
  /// not listed among a row's missing figures.
  bool extra = false;
};

/// The columns in the paper's order: N, the 13 figures, NRAYS, rSI; then TMIN_RSA, TAPP and
/// TR_wall.
inline const std::array<column, 19>& columns() {
  using m = minimum_test_output;
  static const std::array<column, 19> c{{
      {"N", "N", "$N$", figure_format::count, &m::N, false},
      {"NG", "NG", "$N_G$", figure_format::count, &m::NG, false},
      {"NE", "NE", "$N_E$", figure_format::count, &m::NE, false},
      {"NEE", "NEE", "$N_{EE}$", figure_format::count, &m::NEE, false},
      {"NER", "NER", "$N_{ER}$", figure_format::count, &m::NER, false},
      {"rITM", "rITM", "$r_{ITM}$", figure_format::ratio, &m::rITM, false},
      {"NTS", "N̄TS", "$\\bar{N}_{TS}$", figure_format::ratio, &m::NTS, false},
      {"NETS", "N̄ETS", "$\\bar{N}_{ETS}$", figure_format::ratio, &m::NETS, false},
      {"NEETS", "N̄EETS", "$\\bar{N}_{EETS}$", figure_format::ratio, &m::NEETS, false},
      {"TB", "TB[s]", "$T_B$ [s]", figure_format::seconds, &m::TB, true},
      {"TR", "TR[s]", "$T_R$ [s]", figure_format::seconds, &m::TR, true},
      {"YAPP", "YAPP", "$Y_{APP}$", figure_format::ratio, &m::YAPP, true},
      {"YRAT", "YRAT", "$Y_{RAT}$", figure_format::fraction, &m::YRAT, true},
      {"YRUN", "YRUN", "$Y_{RUN}$", figure_format::ratio, &m::YRUN, true},
      {"NRAYS", "NRAYS", "$N_{RAYS}$", figure_format::count, &m::NRAYS, false},
      {"rSI", "rSI", "$r_{SI}$", figure_format::fraction, &m::rSI, false},
      {"TMIN_RSA", "TMIN_RSA[s]", "$T_{MIN\\_RSA}$ [s]", figure_format::seconds, &m::TMIN_RSA,
       true},
      {"TAPP", "TAPP[s]", "$T_{APP}$ [s]", figure_format::seconds, &m::TAPP, true},
      {"TR_wall", "TR_wall[s]", "$T_R$ wall [s]", figure_format::seconds, &m::TR_wall, true, true},
  }};
  return c;
}

/// What one scene × RSA experiment observed; compute() turns it into a row.
struct observations {
  std::string scene;
  std::string rsa;
  std::uint64_t objects = 0;  ///< N

  std::optional<rayprobe::census> census;  ///< S subset; empty when the DS is a black box
  std::string census_reason = "the RSA does not expose its data structure";
  counts counted;  ///< the counted run: queries, hits, tests, steps
  bool tests_observable = true;
  std::string tests_reason = "the RSA's intersection tests are not instrumented";
  bool steps_observable = true;
  std::string steps_reason = "the RSA's traversal is not instrumented";

  /// Seconds, one entry per repeat (empty: not measured).
  std::vector<double> TB, TR, TR_MIN, TMIN_RSA, T_IT;
  /// Wall-clock seconds of each timed run (the parallel speed; empty: not measured).
  std::vector<double> TR_wall;
  std::string TB_estimator = "wall";
  std::string TR_estimator = "wall";
  std::string TMIN_estimator;  ///< the estimator of TMIN_RSA (and so TAPP, YAPP, YRUN)
  std::string T_IT_estimator;
  std::string T_IT_reason = "T_IT not measured";  ///< why T_IT is empty

  /// A time figure whose coefficient of variation over repeats exceeds this is flagged.
  double max_cv = 0.05;
  /// The value that summarises the repeats.
  repeat_summary summary = repeat_summary::median;

  std::map<std::string, std::uint64_t> events;
  std::vector<std::string> notes;
  /// Flags for TMIN_RSA from its estimator (e.g. tests cheaper than the timer's reads).
  std::vector<std::string> TMIN_flags;
  /// Flags for YRAT from T_IT's estimator (e.g. the timers' reads made most of what they timed).
  std::vector<std::string> T_IT_flags;
  /// Samples of this RSA's own replays, kept when TR_MIN and TMIN_RSA hold the pooled replays of
  /// several RSAs (ideal_pool.hpp), by name ("TR_MIN", "TMIN_RSA").
  std::map<std::string, std::vector<double>> own_samples;
};

/// TMIN_RSA, TAPP and TR − TAPP recovered from published TR, YAPP and YRUN.
struct published_times {
  double TMIN_RSA;
  double TAPP;
  double TR_minus_TAPP;
};

/// Recovers the times a published row carries implicitly: TMIN_RSA = TR / (YAPP + YRUN).
inline published_times from_published(double TR, double YAPP, double YRUN) {
  const double tmin = TR / (YAPP + YRUN);
  return {tmin, YAPP * tmin, TR - YAPP * tmin};
}

namespace detail {

inline std::vector<double> pairwise(const std::vector<double>& a, const std::vector<double>& b,
                                    double (*op)(double, double)) {
  std::vector<double> r;
  if (a.empty() || b.empty()) return r;
  if (a.size() == b.size()) {
    for (std::size_t i = 0; i < a.size(); ++i) r.push_back(op(a[i], b[i]));
  } else {  // unpaired repeats: combine the medians only
    r.push_back(op(figure::median_of(a), figure::median_of(b)));
  }
  return r;
}

inline void flag_spread(figure& f, double max_cv) {
  if (f.has_value() && f.has_spread() && f.spread_of().repeats > 1 && f.spread_of().cv > max_cv) {
    f.with_flag("spread CV " + number::fixed(f.spread_of().cv * 100, 1) + "% over " +
                std::to_string(f.spread_of().repeats) + " repeats exceeds " +
                number::fixed(max_cv * 100, 1) + "%: too uncertain to rank");
  }
}

/// The fastest of samples (NaN for none).
inline double fastest_of(const std::vector<double>& v) {
  return v.empty() ? std::nan("") : *std::min_element(v.begin(), v.end());
}

/// A figure derived from times, with its per-repeat samples: their median, or for `fastest` the
/// value computed from the times' fastest repeats; flagged when their spread exceeds max_cv.
inline figure derived_figure(const std::vector<double>& samples, double from_fastest,
                             const std::string& estimator, double max_cv, repeat_summary sm) {
  if (samples.empty()) return figure::undefined("not measured");
  figure f =
      figure::summarised(sm == repeat_summary::fastest ? from_fastest : figure::median_of(samples),
                         samples, estimator);
  flag_spread(f, max_cv);
  return f;
}

/// A time figure from its repeats: their median, or their fastest.
inline figure time_figure(const std::vector<double>& samples, const std::string& estimator,
                          double max_cv, repeat_summary sm = repeat_summary::median) {
  return derived_figure(samples, fastest_of(samples), estimator, max_cv, sm);
}

}  // namespace detail

/// Computes a row from observations: S from the census, D from the counts, Y from the times
/// (paired by repeat when the repeat counts agree, else from medians).
inline minimum_test_output compute(const observations& o) {
  minimum_test_output r;
  r.scene = o.scene;
  r.rsa = o.rsa;
  r.events = o.events;
  r.notes = o.notes;
  r.invariants = o.counted;

  const counts& c = o.counted;
  const std::uint64_t nrays = c.queries(), hits = c.hits();
  r.N = figure::of(static_cast<double>(o.objects));
  r.NRAYS = figure::of(static_cast<double>(nrays));
  r.rSI = nrays ? figure::of(static_cast<double>(hits) / static_cast<double>(nrays))
                : figure::undefined("no queries");

  if (o.census) {
    r.NG = figure::of(static_cast<double>(o.census->NG));
    r.NE = figure::of(static_cast<double>(o.census->NE));
    r.NEE = figure::of(static_cast<double>(o.census->NEE));
    r.NER = figure::of(static_cast<double>(o.census->NER));
  } else {
    r.NG = r.NE = r.NEE = r.NER = figure::not_observable(o.census_reason);
  }

  if (!o.tests_observable)
    r.rITM = figure::not_observable(o.tests_reason);
  else if (hits == 0)
    r.rITM = figure::undefined("no query hits an object");
  else
    r.rITM = figure::of(static_cast<double>(c[counter::tests]) / static_cast<double>(hits));

  auto per_query = [&](counter k) {
    if (!o.steps_observable) return figure::not_observable(o.steps_reason);
    if (nrays == 0) return figure::undefined("no queries");
    return figure::of(static_cast<double>(c[k]) / static_cast<double>(nrays));
  };
  r.NTS = per_query(counter::steps);
  r.NETS = per_query(counter::elementary_steps);
  r.NEETS = per_query(counter::empty_steps);

  const repeat_summary sm = o.summary;
  r.TB = detail::time_figure(o.TB, o.TB_estimator, o.max_cv, sm);
  r.TR = detail::time_figure(o.TR, o.TR_estimator, o.max_cv, sm);
  r.TR_wall = o.TR_wall.empty()
                  ? figure::undefined("wall time not measured")
                  : detail::time_figure(o.TR_wall, "wall", HUGE_VAL, sm);  // not ranked: no flag
  // Without a hit the ideal RSA makes no test: TMIN_RSA = C_succ · NRAYS · rSI = 0 by definition,
  // whatever an estimator measured (an empty batch's clock reads, a difference's noise).
  const std::vector<double> tmin =
      hits == 0 && !o.TMIN_RSA.empty() ? std::vector<double>(o.TMIN_RSA.size(), 0.0) : o.TMIN_RSA;
  r.TMIN_RSA = detail::time_figure(tmin, o.TMIN_estimator, o.max_cv, sm);
  if (r.TMIN_RSA.has_value())
    for (const std::string& f : o.TMIN_flags) r.TMIN_RSA.with_flag(f);
  r.own_samples = o.own_samples;
  // The fastest repeat of each time, from which `fastest` derives TAPP and the ratios.
  const double tr_f = detail::fastest_of(o.TR), tmin_f = detail::fastest_of(tmin),
               tapp_f = detail::fastest_of(o.TR_MIN) - tmin_f, rsa_f = tr_f - tapp_f;

  const auto tapp = detail::pairwise(o.TR_MIN, tmin, [](double a, double b) { return a - b; });
  r.TAPP = detail::derived_figure(tapp, tapp_f, o.TMIN_estimator, o.max_cv, sm);
  if (r.TAPP.has_value() && r.TAPP.value() < 0)
    r.TAPP.with_flag("negative: TR_MIN < TMIN_RSA, the estimator overstates TMIN_RSA");

  const bool tmin_zero = r.TMIN_RSA.has_value() && r.TMIN_RSA.value() <= 0;
  const std::string why_zero =
      hits == 0 ? "TMIN_RSA is 0: no query hits an object" : "TMIN_RSA is not positive";
  std::vector<double> rsa_time;  // TR − TAPP per repeat
  if (!o.TR.empty() && !tapp.empty())
    rsa_time = detail::pairwise(o.TR, tapp, [](double a, double b) { return a - b; });

  if (tmin_zero) {
    r.YAPP = figure::undefined(why_zero);
    r.YRUN = figure::undefined(why_zero);
  } else if (!r.TMIN_RSA.has_value()) {
    r.YAPP = r.YRUN = figure::undefined("TMIN_RSA not measured");
  } else {
    const auto yapp = detail::pairwise(tapp, tmin, [](double a, double b) { return a / b; });
    r.YAPP = yapp.empty()
                 ? figure::undefined("TR_MIN not measured")
                 : detail::derived_figure(yapp, tapp_f / tmin_f, o.TMIN_estimator, o.max_cv, sm);
    const auto yrun = detail::pairwise(rsa_time, tmin, [](double a, double b) { return a / b; });
    r.YRUN = yrun.empty()
                 ? figure::undefined("TR or TR_MIN not measured")
                 : detail::derived_figure(yrun, rsa_f / tmin_f, o.TMIN_estimator, o.max_cv, sm);
  }

  if (!o.tests_observable) {
    r.YRAT = figure::not_observable(o.tests_reason);
  } else if (o.T_IT.empty()) {
    r.YRAT = figure::undefined(o.T_IT_reason);
  } else if (rsa_time.empty()) {
    r.YRAT = figure::undefined("TR or TR_MIN not measured");
  } else {
    const auto yrat = detail::pairwise(o.T_IT, rsa_time, [](double a, double b) { return a / b; });
    r.YRAT = detail::derived_figure(yrat, detail::fastest_of(o.T_IT) / rsa_f, o.T_IT_estimator,
                                    o.max_cv, sm);
    if (r.YRAT.has_value() && (r.YRAT.value() <= 0 || r.YRAT.value() > 1))
      r.YRAT.with_flag("outside (0, 1]: T_IT and TR - TAPP disagree");
    if (r.YRAT.has_value())
      for (const std::string& f : o.T_IT_flags) r.YRAT.with_flag(f);
  }
  return r;
}

}  // namespace rayprobe
