#pragma once
/// \file method/performance_model.hpp
/// The performance model of docs/method.md §3, in two forms:
///
/// * fit_costs: the costs of an intersection test and of a traversal step fitted to the rows of
///   one RSA (eq. 1: TR − TAPP = (N̄IT·C_IT + N̄TS·C_TS)·NRAYS), and — only where eq. 1 explains
///   the times worse than the run-to-run noise — eq. 2's split of the test cost into successful
///   and failed tests. Each fit predicts TR back and reports its error.
/// * explain_times: eq. 1 scene by scene, with each scene's test time as measured (the row's T_IT,
///   so C_IT is that scene's own mix of primitives) and the cost of a step fitted on the other
///   scenes; further terms (docs/method.md §3) are added only where they lower the error on the
///   held-out scenes by more than the noise. Its per-scene errors are predictions, not residuals.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "minimum_test_output.hpp"

namespace rayprobe {

/// A fit of the costs to some rows, and how well it predicts their TR.
struct cost_fit {
  std::string model;    ///< "eq. 1" or "eq. 2"; empty when no fit could be made
  std::string why_not;  ///< why there is no fit (too few rows, missing figures)
  double C_IT = 0;      ///< eq. 1: seconds per intersection test
  double C_TS = 0;      ///< seconds per traversal step
  double C_succ = 0;    ///< eq. 2: seconds per successful test
  double C_fail = 0;    ///< eq. 2: seconds per failed test
  std::vector<std::string> scenes;
  std::vector<double> error;  ///< per row: (TR predicted − TR) / TR
  double max_abs_error = 0;   ///< largest |error|
  double noise = 0;           ///< the rows' median coefficient of variation of TR
  bool valid() const { return !model.empty(); }
};

namespace detail {

/// Least squares without intercept: min |A x − y|², A with k columns, by the normal equations.
inline bool least_squares(const std::vector<std::vector<double>>& a, const std::vector<double>& y,
                          std::vector<double>& x) {
  const std::size_t k = a.empty() ? 0 : a[0].size();
  std::vector<std::vector<double>> m(k, std::vector<double>(k + 1, 0.0));
  for (std::size_t r = 0; r < a.size(); ++r)
    for (std::size_t i = 0; i < k; ++i) {
      for (std::size_t j = 0; j < k; ++j) m[i][j] += a[r][i] * a[r][j];
      m[i][k] += a[r][i] * y[r];
    }
  for (std::size_t c = 0; c < k; ++c) {  // Gaussian elimination with partial pivoting
    std::size_t p = c;
    for (std::size_t r = c + 1; r < k; ++r)
      if (std::fabs(m[r][c]) > std::fabs(m[p][c])) p = r;
    if (std::fabs(m[p][c]) < 1e-300) return false;
    std::swap(m[p], m[c]);
    for (std::size_t r = 0; r < k; ++r) {
      if (r == c) continue;
      const double f = m[r][c] / m[c][c];
      for (std::size_t j = c; j <= k; ++j) m[r][j] -= f * m[c][j];
    }
  }
  x.resize(k);
  for (std::size_t i = 0; i < k; ++i) x[i] = m[i][k] / m[i][i];
  return true;
}

/// The run-to-run noise of some rows: the median of their coefficients of variation (the upper
/// one of an even count).
inline double median_noise(std::vector<double> cvs) {
  std::sort(cvs.begin(), cvs.end());
  return cvs[cvs.size() / 2];
}

}  // namespace detail

/// Fits eq. 1 to the rows (one RSA, several scenes), and eq. 2 when eq. 1's largest TR error
/// exceeds the run-to-run noise and the rows carry the counts of successful tests. A fit with a
/// negative cost is not a cost model: eq. 2 is then dropped, and eq. 1 reported as no fit.
inline cost_fit fit_costs(const std::vector<minimum_test_output>& rows) {
  cost_fit f;
  struct point {
    std::string scene;
    double nrays, nit, nts, nsucc, nfail, tr, tapp, cv;
    bool has_split;
  };
  std::vector<point> pts;
  for (const auto& r : rows) {
    if (!r.NRAYS.has_value() || !r.NTS.has_value() || !r.rITM.has_value() || !r.rSI.has_value() ||
        !r.TR.has_value() || !r.TAPP.has_value() || r.NRAYS.value() <= 0)
      continue;
    point p{r.scene,
            r.NRAYS.value(),
            r.rITM.value() * r.rSI.value(),
            r.NTS.value(),
            0,
            0,
            r.TR.value(),
            r.TAPP.value(),
            r.TR.has_spread() ? r.TR.spread_of().cv : 0.0,
            false};
    if (r.invariants) {
      const double tests = static_cast<double>((*r.invariants)[counter::tests]);
      const double succ = static_cast<double>((*r.invariants)[counter::successes]);
      p.nsucc = succ / p.nrays;
      p.nfail = (tests - succ) / p.nrays;
      p.has_split = tests > 0;
    }
    pts.push_back(p);
  }
  if (pts.size() < 2) {
    f.why_not = "needs at least 2 rows with rITM, N̄TS, TR and TAPP";
    return f;
  }
  std::vector<double> cvs;
  for (const auto& p : pts) cvs.push_back(p.cv);
  f.noise = detail::median_noise(cvs);

  auto evaluate = [&](auto predict) {
    f.scenes.clear();
    f.error.clear();
    f.max_abs_error = 0;
    for (const auto& p : pts) {
      const double tr = predict(p) * p.nrays + p.tapp;
      const double e = p.tr > 0 ? (tr - p.tr) / p.tr : 0.0;
      f.scenes.push_back(p.scene);
      f.error.push_back(e);
      f.max_abs_error = std::max(f.max_abs_error, std::fabs(e));
    }
  };
  std::vector<std::vector<double>> a;
  std::vector<double> y, x;
  for (const auto& p : pts) {
    a.push_back({p.nit, p.nts});
    y.push_back((p.tr - p.tapp) / p.nrays);
  }
  if (!detail::least_squares(a, y, x)) {
    f.why_not = "the rows do not determine the costs (N̄IT and N̄TS proportional)";
    return f;
  }
  if (x[0] < 0 || x[1] < 0) {
    f.why_not =
        "the least-squares costs are negative (the times are too noisy, or the model does not fit)";
    return f;
  }
  f.model = "eq. 1";
  f.C_IT = x[0];
  f.C_TS = x[1];
  evaluate([&](const point& p) { return p.nit * f.C_IT + p.nts * f.C_TS; });

  const bool split =
      std::all_of(pts.begin(), pts.end(), [](const point& p) { return p.has_split; });
  if (f.max_abs_error > f.noise && split && pts.size() >= 3) {
    a.clear();
    for (const auto& p : pts) a.push_back({p.nsucc, p.nfail, p.nts});
    std::vector<double> x2;
    if (detail::least_squares(a, y, x2) && x2[0] >= 0 && x2[1] >= 0 &&
        x2[2] >= 0) {  // costs are not negative
      cost_fit g = f;
      g.model = "eq. 2";
      g.C_succ = x2[0];
      g.C_fail = x2[1];
      g.C_TS = x2[2];
      std::swap(f, g);
      evaluate(
          [&](const point& p) { return p.nsucc * f.C_succ + p.nfail * f.C_fail + p.nts * f.C_TS; });
      if (f.max_abs_error >= g.max_abs_error)
        std::swap(f, g);  // keep eq. 2 only if it explains more
    }
  }
  return f;
}

/// A term of explain_times' model: what a scene's rows give per query, times a cost per unit.
enum class model_term {
  steps,        ///< N̄TS: every traversal step at one cost (eq. 1's C_TS)
  leaf_steps,   ///< N̄ETS: what an elementary step costs beyond a generic one
  empty_steps,  ///< N̄EETS: what an empty elementary step costs beyond another elementary one
  per_query,    ///< 1: what a query costs before its first step (set-up, the root's clip)
  memory,       ///< N̄TS·log2(NG + NE): steps that cost more as the structure outgrows the caches
  tests         ///< N̄IT: eq. 1's C_IT where the rows lack a measured T_IT; else what a test
                ///< costs beyond the T_IT its timers measured (the loop and bookkeeping around it)
};

/// The term's name in reports: "steps", "leaf steps", "empty steps", "per query", "memory",
/// "tests".
inline const char* name(model_term t) {
  switch (t) {
    case model_term::steps:
      return "steps";
    case model_term::leaf_steps:
      return "leaf steps";
    case model_term::empty_steps:
      return "empty steps";
    case model_term::per_query:
      return "per query";
    case model_term::memory:
      return "memory";
    case model_term::tests:
      return "tests";
  }
  return "?";
}

/// One scene's time as explain_times predicts it from the other scenes.
struct scene_prediction {
  std::string scene;
  double measured = 0;   ///< TR − TAPP, seconds
  double predicted = 0;  ///< TR − TAPP predicted with the costs fitted on the other scenes
  double tests = 0;      ///< of predicted: the test time (measured T_IT, or N̄IT·C_IT·NRAYS)
  double error = 0;      ///< (predicted − measured) / measured
  double tr_error = 0;   ///< the same error relative to TR: (predicted − measured) / TR
  /// The row's YRAT is flagged (e.g. per-call timers whose reads made most of what they timed):
  /// the measured T_IT this prediction rests on is uncertain.
  bool tests_uncertain = false;
};

/// explain_times' model of one RSA's rows.
struct scene_model {
  std::string why_not;            ///< why there is no model (too few rows, missing figures)
  bool measured_tests = false;    ///< the test time is each row's measured T_IT (else fitted)
  std::vector<model_term> terms;  ///< the terms kept, in the order they were added
  std::vector<double> costs;      ///< their costs fitted on every scene, seconds per unit
  std::vector<scene_prediction> scenes;  ///< held-out predictions, in the rows' order
  double rms_error = 0;                  ///< root mean square of the scenes' errors
  double max_abs_error = 0;              ///< largest |error|
  double noise = 0;  ///< median over the rows of the coefficient of variation of TR − TAPP
  /// Every set of terms tried, as "measured T_IT + steps + per query", with its held-out rms
  /// error (NaN: some held-out fit was singular or had a negative cost).
  std::vector<std::pair<std::string, double>> tried;
  bool valid() const { return why_not.empty() && !scenes.empty(); }
};

namespace detail {

struct model_point {
  std::string scene;
  double y = 0;      ///< (TR − TAPP) per query
  double tests = 0;  ///< measured T_IT per query (measured_tests)
  double nit = 0, nts = 0, nets = 0, neets = 0, nodes = 0, nrays = 0, tr = 0, cv = 0;
  bool tests_uncertain = false;  ///< the row's YRAT is flagged
  double unit(model_term t) const {
    switch (t) {
      case model_term::steps:
        return nts;
      case model_term::leaf_steps:
        return nets;
      case model_term::empty_steps:
        return neets;
      case model_term::per_query:
        return 1.0;
      case model_term::memory:
        return nts * std::log2(std::max(nodes, 2.0));
      case model_term::tests:
        return nit;
    }
    return 0;
  }
};

/// Costs of the terms fitted to the points other than `skip` (all when skip is npos), by least
/// squares on the relative errors (each point weighted by 1/y); false for a singular or a
/// negative fit.
inline bool fit_terms(const std::vector<model_point>& pts, const std::vector<model_term>& terms,
                      bool measured_tests, std::size_t skip, std::vector<double>& x) {
  std::vector<std::vector<double>> a;
  std::vector<double> b;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (i == skip) continue;
    const model_point& p = pts[i];
    std::vector<double> row;
    for (model_term t : terms) row.push_back(p.unit(t) / p.y);
    a.push_back(row);
    b.push_back((p.y - (measured_tests ? p.tests : 0.0)) / p.y);
  }
  if (a.size() < terms.size() + 1 || !least_squares(a, b, x)) return false;
  return std::all_of(x.begin(), x.end(), [](double c) { return c >= 0 && std::isfinite(c); });
}

inline double predict(const model_point& p, const std::vector<model_term>& terms,
                      const std::vector<double>& x, bool measured_tests) {
  double y = measured_tests ? p.tests : 0.0;
  for (std::size_t k = 0; k < terms.size(); ++k) y += x[k] * p.unit(terms[k]);
  return y;
}

/// Each point predicted from the others; false when some fit fails.
inline bool held_out(const std::vector<model_point>& pts, const std::vector<model_term>& terms,
                     bool measured_tests, std::vector<double>& pred) {
  pred.assign(pts.size(), 0);
  std::vector<double> x;
  for (std::size_t j = 0; j < pts.size(); ++j) {
    if (!fit_terms(pts, terms, measured_tests, j, x)) return false;
    pred[j] = predict(pts[j], terms, x, measured_tests);
  }
  return true;
}

inline double rms_relative(const std::vector<model_point>& pts, const std::vector<double>& pred) {
  double s = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double e = (pred[i] - pts[i].y) / pts[i].y;
    s += e * e;
  }
  return std::sqrt(s / static_cast<double>(pts.size()));
}

inline std::string terms_text(const std::vector<model_term>& terms, bool measured_tests) {
  std::string s = measured_tests ? "measured T_IT" : "";
  for (model_term t : terms) s += (s.empty() ? "" : " + ") + std::string(name(t));
  return s;
}

}  // namespace detail

/// Eq. 1 scene by scene for one RSA's rows (one per scene): TR − TAPP = T_IT + N̄TS·C_TS·NRAYS,
/// with T_IT as each row measured it and C_TS fitted on the other rows, so that every scene's
/// error is a prediction. Then, greedily, the candidate term (leaf steps, empty steps, per
/// query, memory, tests: a cost per test beyond the measured T_IT) that lowers the held-out rms
/// error most is added while it lowers it by more
/// than the noise (the rows' median CV of TR − TAPP, at least 1%). Rows without a measured T_IT
/// make the test cost a fitted term too (eq. 1 as fit_costs fits it). Costs are never negative:
/// a set of terms whose fit has one is not used.
inline scene_model explain_times(const std::vector<minimum_test_output>& rows) {
  scene_model m;
  std::vector<detail::model_point> pts;
  bool all_tit = true, all_census = true;
  for (const auto& r : rows) {
    if (!r.NRAYS.has_value() || !r.NTS.has_value() || !r.NETS.has_value() || !r.NEETS.has_value() ||
        !r.TR.has_value() || !r.TAPP.has_value() || r.NRAYS.value() <= 0 ||
        !(r.TR.value() > r.TAPP.value()))
      continue;
    detail::model_point p;
    p.scene = r.scene;
    p.nrays = r.NRAYS.value();
    p.tr = r.TR.value();
    p.y = (r.TR.value() - r.TAPP.value()) / p.nrays;
    p.nts = r.NTS.value();
    p.nets = r.NETS.value();
    p.neets = r.NEETS.value();
    p.nit = r.rITM.has_value() && r.rSI.has_value() ? r.rITM.value() * r.rSI.value() : 0.0;
    const bool census = r.NG.has_value() && r.NE.has_value();
    p.nodes = census ? r.NG.value() + r.NE.value() : 0.0;
    all_census = all_census && census;
    if (r.YRAT.has_value()) {
      p.tests = r.YRAT.value() * p.y;
      p.tests_uncertain = r.YRAT.flagged();
    } else {
      all_tit = false;
    }
    p.cv = r.TR.has_spread() ? r.TR.spread_of().cv * r.TR.value() / (r.TR.value() - r.TAPP.value())
                             : 0.0;
    pts.push_back(p);
  }
  if (pts.size() < 3) {
    m.why_not = "needs at least 3 rows with N̄TS, N̄ETS, N̄EETS, TR > TAPP";
    return m;
  }
  m.measured_tests = all_tit;
  std::vector<double> cvs;
  for (const auto& p : pts) cvs.push_back(p.cv);
  m.noise = detail::median_noise(cvs);
  const double step_needed = std::max(m.noise, 0.01);

  std::vector<model_term> terms{model_term::steps};
  if (!all_tit) terms.insert(terms.begin(), model_term::tests);
  std::vector<double> pred;
  if (!detail::held_out(pts, terms, all_tit, pred)) {
    m.why_not = "no fit of " + detail::terms_text(terms, all_tit) +
                " without a negative cost on every held-out scene";
    return m;
  }
  double best = detail::rms_relative(pts, pred);
  m.tried.push_back({detail::terms_text(terms, all_tit), best});
  std::vector<model_term> candidates{model_term::leaf_steps, model_term::empty_steps,
                                     model_term::per_query};
  if (all_census) candidates.push_back(model_term::memory);
  if (all_tit) candidates.push_back(model_term::tests);
  for (;;) {
    std::size_t pick = candidates.size();
    double pick_rms = best;
    std::vector<double> pick_pred;
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      std::vector<model_term> t = terms;
      t.push_back(candidates[c]);
      std::vector<double> p2;
      if (t.size() + 2 > pts.size()) continue;
      if (!detail::held_out(pts, t, all_tit, p2)) {
        m.tried.push_back({detail::terms_text(t, all_tit), std::nan("")});  // no usable fit
        continue;
      }
      const double e = detail::rms_relative(pts, p2);
      m.tried.push_back({detail::terms_text(t, all_tit), e});
      if (e < pick_rms) {
        pick = c;
        pick_rms = e;
        pick_pred = p2;
      }
    }
    if (pick == candidates.size() || best - pick_rms <= step_needed) break;
    terms.push_back(candidates[pick]);
    candidates.erase(candidates.begin() + static_cast<std::ptrdiff_t>(pick));
    best = pick_rms;
    pred = pick_pred;
  }
  m.terms = terms;
  if (!detail::fit_terms(pts, terms, all_tit, static_cast<std::size_t>(-1), m.costs))
    m.costs.assign(terms.size(), std::nan(""));
  m.rms_error = best;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const detail::model_point& p = pts[i];
    scene_prediction s;
    s.scene = p.scene;
    s.measured = p.y * p.nrays;
    s.predicted = pred[i] * p.nrays;
    s.tests = (all_tit ? p.tests : p.nit * m.costs[0]) * p.nrays;
    s.error = (s.predicted - s.measured) / s.measured;
    s.tr_error = (s.predicted - s.measured) / p.tr;
    s.tests_uncertain = all_tit && p.tests_uncertain;
    m.max_abs_error = std::max(m.max_abs_error, std::fabs(s.error));
    m.scenes.push_back(s);
  }
  return m;
}

}  // namespace rayprobe
