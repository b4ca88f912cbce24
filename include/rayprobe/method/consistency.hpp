#pragma once
/// \file method/consistency.hpp
/// The consistency check between RSAs on one scene (docs/method.md §4): TAPP and TMIN_RSA do not
/// depend on the RSA, so neither does YAPP = TAPP / TMIN_RSA, and the YAPPs of two RSAs must
/// agree. A disagreement larger than the tolerance is judged against the repeats' spreads:
/// within them the run was too noisy to check, and the flag says so instead of blaming the RSAs;
/// beyond them it is a difference between the RSAs' replays or a drift of the machine's speed
/// between their experiments (which run one after another), and the flag names both.

#include <string>
#include <vector>

#include "figure.hpp"
#include "number.hpp"

namespace rayprobe {

/// What is known of the RSAs' replays on the scene.
enum class replays_known : unsigned char {
  unknown,  ///< the recordings were not compared
  same,     ///< the recordings are identical: every replay makes the same tests
  differ    ///< the recordings differ: the replays test other objects on some queries
};

/// The flag for the YAPPs of several RSAs on one scene, or an empty string when they agree within
/// `tolerance` (relative, largest over smallest) or fewer than two of them have a value. With
/// identical recordings, a disagreement beyond the spreads can only be the machine's.
inline std::string yapp_disagreement(const std::vector<const figure*>& yapps,
                                     double tolerance = 0.05,
                                     replays_known replays = replays_known::unknown) {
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
  const bool same = replays == replays_known::same;
  std::string judged = "one run each, no spread to judge by";
  if (lo->has_spread() && hi->has_spread()) {
    if (hi->spread_of().min <= lo->spread_of().max)
      judged = "within the spread of the repeats: too noisy to check";
    else if (same)
      judged =
          "beyond the spread of the repeats: the machine's speed drifted between their experiments";
    else if (replays == replays_known::differ)
      judged =
          "beyond the spread of the repeats (their recordings differ, so their replays test other "
          "objects; or the machine's speed drifted between their experiments)";
    else
      judged =
          "beyond the spread of the repeats (a difference between the RSAs' replays, or the "
          "machine's speed drifting between their experiments)";
  }
  if (same) judged += "; their recordings are identical, so every replay makes the same tests";
  return "YAPP differs by " + rayprobe::number::fixed(d * 100, 1) +
         "% between the RSAs on this scene, " + judged + " (target: within " +
         rayprobe::number::fixed(tolerance * 100, 0) + "%)";
}

}  // namespace rayprobe
