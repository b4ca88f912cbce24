#pragma once
/// \file consistency.hpp
/// The consistency check between RSAs on one scene (METHOD.md §4): TAPP and TMIN_RSA do not
/// depend on the RSA, so neither does YAPP = TAPP / TMIN_RSA, and the YAPPs of two RSAs must
/// agree. A disagreement larger than the tolerance is judged against the repeats' spreads:
/// within them the run was too noisy to check, and the flag says so instead of blaming the RSAs;
/// beyond them it is a difference between the RSAs' replays or a drift of the machine's speed
/// between their experiments (which run one after another), and the flag names both.

#include <cstdio>
#include <string>
#include <vector>

#include "figure.hpp"

namespace rayprobe {

/// The flag for the YAPPs of several RSAs on one scene, or an empty string when they agree within
/// `tolerance` (relative, largest over smallest) or fewer than two of them have a value.
inline std::string yapp_disagreement(const std::vector<const figure*>& yapps, double tolerance = 0.05) {
  const figure* lo = nullptr;
  const figure* hi = nullptr;
  for (const figure* f : yapps) {
    if (!f || !f->has_value()) continue;
    if (!lo || f->value() < lo->value()) lo = f;
    if (!hi || f->value() > hi->value()) hi = f;
  }
  if (!lo || lo == hi || !(lo->value() > 0)) return {};
  const double d = hi->value() / lo->value() - 1;
  if (d <= tolerance) return {};
  char buf[320];
  const char* judged = "one run each, no spread to judge by";
  if (lo->has_spread() && hi->has_spread())
    judged = hi->spread_of().min <= lo->spread_of().max
                 ? "within the spread of the repeats: too noisy to check"
                 : "beyond the spread of the repeats (a difference between the RSAs' replays, or the "
                   "machine's speed drifting between their experiments)";
  std::snprintf(buf, sizeof buf, "YAPP differs by %.1f%% between the RSAs on this scene, %s (target: within %.0f%%)",
                d * 100, judged, tolerance * 100);
  return buf;
}

}  // namespace rayprobe
