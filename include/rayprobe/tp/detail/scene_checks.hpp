#pragma once
/// \file tp/detail/scene_checks.hpp
/// The checks of several RSAs' experiments on one scene (tp/scene_experiments.hpp): the pooled
/// ideal RSA, the invariants every exact RSA must share, whether their recordings agree, and
/// whether their YAPPs do.

#include <algorithm>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "../../method/consistency.hpp"
#include "../../method/ideal_pool.hpp"
#include "../../probe/error.hpp"
#include "../counts.hpp"
#include "../experiment.hpp"

namespace rayprobe::tp::detail {

/// One RSA's experiment as the checks see it.
struct scene_entry {
  experiment_result* result;
  bool exact_tests;
};

/// Pools the replays of the exact RSAs whose recordings are identical (same digest) into one
/// ideal RSA (method/ideal_pool.hpp), and computes their rows again.
inline void pool_identical_replays(const std::vector<scene_entry>& es) {
  std::map<std::uint64_t, std::vector<experiment_result*>> by_digest;
  for (const scene_entry& e : es)
    if (e.exact_tests) by_digest[e.result->recording_digest].push_back(e.result);
  for (const auto& [digest, group] : by_digest) {
    if (group.size() < 2) continue;
    std::vector<observations*> obs;
    for (experiment_result* r : group) obs.push_back(&r->observed);
    pool_ideal(obs);
    for (experiment_result* r : group) r->row = compute(r->observed);
  }
}

/// The scene's invariants: the first exact RSA's, which every exact RSA must give (divergence_error
/// otherwise: one of them is wrong). An RSA with float tests may differ on rare grazing rays: its
/// row says so, and so does a line of `notes` ("<rsa>: …"). Without an exact RSA, the first one's.
inline std::optional<ray_counts> check_invariants(const std::string& scene,
                                                  const std::vector<scene_entry>& es,
                                                  std::vector<std::string>& notes) {
  const auto exact =
      std::find_if(es.begin(), es.end(), [](const scene_entry& e) { return e.exact_tests; });
  if (exact == es.end()) {
    if (es.empty()) return std::nullopt;
    return es.front().result->counted.counts;
  }
  const ray_counts first = exact->result->counted.counts;
  for (const scene_entry& e : es) {
    const ray_counts& c = e.result->counted.counts;
    if (c == first) continue;
    minimum_test_output& row = e.result->row;
    if (e.exact_tests)
      RAYPROBE_THROW(
          divergence_error("rayprobe.experiment", scene + ": " + row.rsa + " gives invariants " +
                                                      c.str() + ", the first exact RSA gave " +
                                                      first.str() + " — one of the RSAs is wrong"));
    const std::string what =
        "invariants differ from the exact RSAs' (its float tests on grazing rays): " + c.str() +
        " against " + first.str();
    row.notes.push_back(what);
    notes.push_back(row.rsa + ": " + what);
  }
  return first;
}

/// Whether the RSAs' recordings are identical (unknown for one RSA); where they differ, every
/// row says so.
inline replays_known compare_recordings(const std::vector<scene_entry>& es) {
  if (es.size() < 2) return replays_known::unknown;
  const std::uint64_t d = es.front().result->recording_digest;
  const bool same = std::all_of(
      es.begin(), es.end(), [&](const scene_entry& e) { return e.result->recording_digest == d; });
  if (same) return replays_known::same;
  for (const scene_entry& e : es)
    e.result->row.notes.push_back(
        "the RSAs' recordings differ on this scene: their replays test other objects on some "
        "queries");
  return replays_known::differ;
}

/// YAPP must agree between the RSAs on one scene (TAPP and TMIN_RSA do not depend on the RSA;
/// with identical recordings only the machine can part them): where it does not, every row's
/// YAPP carries the flag.
inline void flag_yapp(const std::vector<scene_entry>& es, replays_known replays, double tolerance) {
  std::vector<const figure*> yapps;
  for (const scene_entry& e : es) yapps.push_back(&e.result->row.YAPP);
  const std::string flag = yapp_disagreement(yapps, tolerance, replays);
  if (flag.empty()) return;
  for (const scene_entry& e : es) e.result->row.YAPP.with_flag(flag);
}

}  // namespace rayprobe::tp::detail
