#pragma once
/// \file method/figure.hpp
/// One figure of the minimum test output: a value, or "undefined" / "not observable" with the
/// reason — never a 0 standing in for either — plus, for time figures, the estimator that produced
/// it and its spread over repeats, and a flag when that spread is too large to rank two RSAs.

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace rayprobe {

/// Whether a figure holds a value.
enum class figure_state : unsigned char {
  value,          ///< a measured or computed number
  undefined,      ///< the definition has no value here (rITM when no query hits)
  not_observable  ///< the RSA does not expose what the figure needs (a black box's NG)
};

/// Which value summarises a time figure's repeats: their median, or the fastest repeat (the one
/// least disturbed where interference only adds time; where the machine's speed also varies the
/// other way, the median is the safer). Figures derived from times (TAPP, YAPP, YRUN, YRAT) are,
/// for `median`, the median of their per-repeat values, and for `fastest`, computed from the
/// fastest repeat of each time.
enum class repeat_summary : unsigned char { median, fastest };

/// Spread of a figure over repeated runs.
struct spread {
  double min = 0;   ///< smallest repeat
  double max = 0;   ///< largest repeat
  double cv = 0;    ///< coefficient of variation (sample standard deviation / mean)
  int repeats = 0;  ///< number of repeats
};

/// One figure of a row.
class figure {
 public:
  figure() : state_(figure_state::undefined), reason_("not measured") {}
  /// A defined value.
  static figure of(double v) {
    figure f;
    f.state_ = figure_state::value;
    f.value_ = v;
    f.reason_.clear();
    return f;
  }
  /// No value by definition, with the reason.
  static figure undefined(std::string why) {
    figure f;
    f.reason_ = std::move(why);
    return f;
  }
  /// Not observable for this RSA, with the reason.
  static figure not_observable(std::string why) {
    figure f;
    f.state_ = figure_state::not_observable;
    f.reason_ = std::move(why);
    return f;
  }
  /// The median of repeated samples, with their spread.
  static figure of_samples(const std::vector<double>& samples, std::string estimator = {}) {
    if (samples.empty()) return undefined("no samples");
    return summarised(median_of(samples), samples, std::move(estimator));
  }
  /// A value summarising repeated samples (their median, their fastest, or one computed from
  /// other figures' summaries), with the samples' spread; the samples are kept in repeat order.
  static figure summarised(double value, const std::vector<double>& samples,
                           std::string estimator = {}) {
    if (samples.empty()) return undefined("no samples");
    figure f = of(value);
    const std::size_t n = samples.size();
    double mean = 0;
    for (double x : samples) mean += x;
    mean /= static_cast<double>(n);
    double var = 0;
    for (double x : samples) var += (x - mean) * (x - mean);
    var = n > 1 ? var / static_cast<double>(n - 1) : 0.0;
    const auto [lo, hi] = std::minmax_element(samples.begin(), samples.end());
    f.spread_ =
        spread{*lo, *hi, mean != 0 ? std::sqrt(var) / std::fabs(mean) : 0.0, static_cast<int>(n)};
    f.has_spread_ = true;
    f.samples_ = samples;
    f.estimator_ = std::move(estimator);
    return f;
  }
  /// The median of samples (NaN for none).
  static double median_of(std::vector<double> s) {
    if (s.empty()) return std::nan("");
    std::sort(s.begin(), s.end());
    const std::size_t n = s.size();
    return n % 2 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
  }

  figure_state state() const { return state_; }
  /// True when the figure holds a value.
  bool has_value() const { return state_ == figure_state::value; }
  /// The value (NaN when there is none).
  double value() const { return has_value() ? value_ : std::nan(""); }
  /// Why there is no value (empty when there is one).
  const std::string& reason() const { return reason_; }

  /// The estimator that produced a time figure, e.g. "replay-difference".
  const std::string& estimator() const { return estimator_; }
  figure& with_estimator(std::string e) {
    estimator_ = std::move(e);
    return *this;
  }
  /// Whether repeats gave a spread.
  bool has_spread() const { return has_spread_; }
  const rayprobe::spread& spread_of() const { return spread_; }
  figure& with_spread(const rayprobe::spread& s) {
    spread_ = s;
    has_spread_ = true;
    return *this;
  }
  /// The repeats' samples in repeat order (empty when not kept, e.g. read from an older file).
  const std::vector<double>& samples() const { return samples_; }
  figure& with_samples(std::vector<double> s) {
    samples_ = std::move(s);
    return *this;
  }

  /// Whether the figure is flagged as too uncertain (or otherwise suspect), and why.
  bool flagged() const { return !flag_.empty(); }
  const std::string& flag() const { return flag_; }
  figure& with_flag(std::string why) {
    if (!flag_.empty()) flag_ += "; ";
    flag_ += why;
    return *this;
  }

 private:
  figure_state state_;
  double value_ = 0;
  std::string reason_;
  std::string estimator_;
  rayprobe::spread spread_{};
  bool has_spread_ = false;
  std::vector<double> samples_;
  std::string flag_;
};

}  // namespace rayprobe
