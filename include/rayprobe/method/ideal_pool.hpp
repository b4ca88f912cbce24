#pragma once
/// \file method/ideal_pool.hpp
/// One ideal RSA per scene. The ideal RSA of a scene and testing procedure does not depend on the
/// RSA being measured: where the recordings of several RSAs on a scene are identical, their replays
/// make the same tests, and each RSA's replays are repeats of one measurement. Pooling them gives
/// every row of the scene the same TMIN_RSA, TAPP and YAPP, and each RSA's YRUN is measured against
/// the scene's ideal RSA rather than its own few replays.

#include <cstddef>
#include <string>
#include <vector>

#include "../probe/error.hpp"
#include "figure.hpp"
#include "minimum_test_output.hpp"

namespace rayprobe {

/// Pools the replays of experiments whose recordings are identical (the caller's proof, e.g.
/// equal recordings or digests): repeat i's TMIN_RSA becomes the median over the experiments of
/// their repeat i's TMIN_RSA, and its TAPP the median of their TAPP = TR_MIN − TMIN_RSA (so
/// TR_MIN = TMIN_RSA + TAPP). Repeats stay paired with each RSA's timed run of the same round.
/// Each experiment keeps its own samples in own_samples, and a note says what was pooled. Fewer
/// than two experiments: nothing to pool. usage_error when their repeats differ in number.
inline void pool_ideal(const std::vector<observations*>& obs) {
  if (obs.size() < 2) return;
  const std::size_t k = obs.front()->TR_MIN.size();
  for (const observations* o : obs)
    if (o->TR_MIN.size() != k || o->TMIN_RSA.size() != k)
      RAYPROBE_THROW(
          usage_error("rayprobe.pool", "the replays to pool have different numbers of repeats (" +
                                           std::to_string(k) + " and " +
                                           std::to_string(o->TR_MIN.size()) + ")"));
  if (k == 0) return;
  std::vector<double> tmin(k), tapp(k);
  for (std::size_t i = 0; i < k; ++i) {
    std::vector<double> t, a;
    for (const observations* o : obs) {
      t.push_back(o->TMIN_RSA[i]);
      a.push_back(o->TR_MIN[i] - o->TMIN_RSA[i]);
    }
    tmin[i] = figure::median_of(t);
    tapp[i] = figure::median_of(a);
  }
  const std::string note =
      "TMIN_RSA and TAPP pooled over the identical replays of " + std::to_string(obs.size()) +
      " RSAs on this scene (each repeat the median of theirs; own_samples keeps this RSA's)";
  for (observations* o : obs) {
    o->own_samples["TR_MIN"] = o->TR_MIN;
    o->own_samples["TMIN_RSA"] = o->TMIN_RSA;
    o->TMIN_RSA = tmin;
    for (std::size_t i = 0; i < k; ++i) o->TR_MIN[i] = tmin[i] + tapp[i];
    o->notes.push_back(note);
  }
}

}  // namespace rayprobe
