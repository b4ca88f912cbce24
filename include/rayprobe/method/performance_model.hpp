#pragma once
/// \file method/performance_model.hpp
/// The performance model of docs/method.md §3: the costs of an intersection test and of a traversal
/// step fitted to the rows of one RSA (eq. 1: TR − TAPP = (N̄IT·C_IT + N̄TS·C_TS)·NRAYS), and —
/// only where eq. 1 explains the times worse than the run-to-run noise — eq. 2's split of the test
/// cost into successful and failed tests. Each fit predicts TR back and reports its error.

#include <algorithm>
#include <cmath>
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
  std::sort(cvs.begin(), cvs.end());
  f.noise = cvs[cvs.size() / 2];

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

}  // namespace rayprobe
