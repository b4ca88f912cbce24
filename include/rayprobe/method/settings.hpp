#pragma once
/// \file method/settings.hpp
/// The protocol's choices as types, each with the one parser of its text and its name: how a
/// time figure's repeats are summarised (repeat_summary), the estimator of TMIN_RSA of an
/// in-process measurement (tmin_estimator) and the estimator of T_IT (t_it_estimator). A
/// program parses its input into these once, where it arrives; the library takes only the types.

#include <string>
#include <string_view>
#include <vector>

#include "../probe/error.hpp"
#include "figure.hpp"

namespace rayprobe {

/// The estimator of TMIN_RSA of rayprobe::measure (an in-process renderer).
enum class tmin_estimator {
  batch,    ///< the checked replay's tests re-timed in tight loops, in CPU time (the default)
  per_call  ///< a replay of its own with a cycle-counter pair around each test, their cost
            ///< subtracted
};

/// The estimator of T_IT (and so YRAT).
enum class t_it_estimator {
  per_call,  ///< the RSA's own tests timed by the hooks in a run of their own (test_timing_counts)
  cost_model,  ///< N_succ·C_succ + N_fail·C_fail, C_succ from TMIN_RSA, C_fail from failing tests
  none         ///< not measured: YRAT undefined
};

/// The estimator's name, as the rows carry it: "batch" or "per-call".
inline const char* name(tmin_estimator e) {
  return e == tmin_estimator::batch ? "batch" : "per-call";
}

/// The estimator's name: "per-call", "cost-model" or "none".
inline const char* name(t_it_estimator e) {
  switch (e) {
    case t_it_estimator::per_call:
      return "per-call";
    case t_it_estimator::cost_model:
      return "cost-model";
    case t_it_estimator::none:
      return "none";
  }
  return "?";
}

/// The summary's name: "median" or "fastest".
inline const char* name(repeat_summary s) {
  return s == repeat_summary::fastest ? "fastest" : "median";
}

/// The names a parser below accepts, in the order of the enum (for a program's choices).
inline std::vector<std::string> tmin_estimator_names() { return {"batch", "per-call"}; }
inline std::vector<std::string> t_it_estimator_names() {
  return {"per-call", "cost-model", "none"};
}
inline std::vector<std::string> repeat_summary_names() { return {"median", "fastest"}; }

namespace detail {
[[noreturn]] inline void unknown_choice(const char* what, std::string_view text,
                                        const std::vector<std::string>& names) {
  std::string list;
  for (std::size_t i = 0; i < names.size(); ++i)
    list += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  RAYPROBE_THROW(usage_error(
      "rayprobe.settings",
      "unknown " + std::string(what) + " '" + std::string(text) + "' (expected " + list + ")"));
}
}  // namespace detail

/// "batch" or "per-call"; usage_error otherwise.
inline tmin_estimator parse_tmin_estimator(std::string_view s) {
  if (s == "batch") return tmin_estimator::batch;
  if (s == "per-call") return tmin_estimator::per_call;
  detail::unknown_choice("TMIN_RSA estimator", s, tmin_estimator_names());
}

/// "per-call", "cost-model" or "none"; usage_error otherwise.
inline t_it_estimator parse_t_it_estimator(std::string_view s) {
  if (s == "per-call") return t_it_estimator::per_call;
  if (s == "cost-model") return t_it_estimator::cost_model;
  if (s == "none") return t_it_estimator::none;
  detail::unknown_choice("T_IT estimator", s, t_it_estimator_names());
}

/// "median" or "fastest"; usage_error otherwise.
inline repeat_summary parse_repeat_summary(std::string_view s) {
  if (s == "median") return repeat_summary::median;
  if (s == "fastest") return repeat_summary::fastest;
  detail::unknown_choice("summary", s, repeat_summary_names());
}

}  // namespace rayprobe
