#pragma once
/// \file rsa/shooter.hpp
/// The one small query interface between a testing procedure and an RSA — closest hit, and any
/// hit up to a distance — implemented by every reference RSA, the replayer of the ideal RSA and
/// the adapters; and the adapter that turns an RSA's templated traversal into a shooter that
/// counts (or, for timed runs, one with the counters compiled out).

#include <cstdint>
#include <memory>
#include <string>

#include "../probe/census.hpp"
#include "../probe/counters.hpp"
#include "../probe/recording.hpp"
#include "../probe/test_timing_counts.hpp"
#include "../scene/ray.hpp"

namespace rayprobe::rsa {

using scene::hit;
using scene::ray;

/// The id of no object.
inline constexpr std::uint32_t no_object = 0xFFFFFFFFu;

/// A deterministic key of a query: the testing procedure's work unit (e.g. a tile) and the
/// query's index within that unit (rayprobe/probe/recording.hpp). The same scene and TP give every
/// query the same key on every run, whatever the thread count — what a recording is keyed by.
using rayprobe::query_key;

/// The answer of a closest-hit query: the object's id (no_object for a miss) and the hit.
struct closest_hit {
  std::uint32_t id = no_object;
  scene::hit hit{};
  bool found() const { return id != no_object; }
};

/// The query interface. Calls may come from several threads at once.
class shooter {
 public:
  virtual ~shooter() = default;
  /// The closest object the ray meets in [tmin, tmax].
  virtual closest_hit closest(const ray& r, query_kind kind, const query_key& key) const = 0;
  /// Any object the ray meets in [tmin, tmax] (a shadow query); its id, or no_object.
  virtual std::uint32_t occluded(const ray& r, query_kind kind, const query_key& key) const = 0;
  /// Name with settings, e.g. "grid:rule=woo,D=1".
  virtual std::string name() const = 0;
};

/// Adapts an RSA to shooter. The RSA provides
///   template <class Counts> closest_hit closest(const ray&, Counts&) const;
///   template <class Counts> std::uint32_t occluded(const ray&, Counts&) const;
///   std::string name() const;
/// and counts into the Counts it is given (rayprobe::query_counts or rayprobe::no_counts):
/// steps by Counts::step / leaf / inner, tests by Counts::test. With query_counts each query is
/// committed to this thread's totals at its end; with no_counts nothing is counted at all.
template <class RSA, class Counts>
class rsa_shooter final : public shooter {
 public:
  explicit rsa_shooter(std::shared_ptr<const RSA> rsa) : rsa_(std::move(rsa)) {}
  closest_hit closest(const ray& r, query_kind kind, const query_key&) const override {
    Counts c;
    closest_hit h = rsa_->closest(r, c);
    rayprobe::commit(kind, h.found(), c);
    return h;
  }
  std::uint32_t occluded(const ray& r, query_kind kind, const query_key&) const override {
    Counts c;
    const std::uint32_t id = rsa_->occluded(r, c);
    rayprobe::commit(kind, id != no_object, c);
    return id;
  }
  std::string name() const override { return rsa_->name(); }
  /// The RSA behind the shooter.
  const RSA& rsa() const { return *rsa_; }

 private:
  std::shared_ptr<const RSA> rsa_;
};

/// A built RSA: a counting shooter, a shooter with the counters compiled out (for timed runs),
/// one that times its intersection tests (T_IT by per-call timers, test_timing_counts.hpp), its
/// census and its build time.
struct built_rsa {
  std::string name;
  std::shared_ptr<const shooter> counted;
  std::shared_ptr<const shooter> timed;
  std::shared_ptr<const shooter> test_timed;  ///< null: the RSA's tests cannot be timed so
  rayprobe::census census;
  double build_seconds = 0;
};

/// Wraps a built RSA into both shooters.
template <class RSA>
built_rsa make_built(std::shared_ptr<const RSA> rsa, double build_seconds) {
  built_rsa b;
  b.name = rsa->name();
  b.census = rsa->census();
  b.build_seconds = build_seconds;
  b.counted = std::make_shared<rsa_shooter<RSA, rayprobe::query_counts>>(rsa);
  b.timed = std::make_shared<rsa_shooter<RSA, rayprobe::no_counts>>(rsa);
  b.test_timed = std::make_shared<rsa_shooter<RSA, rayprobe::test_timing_counts>>(rsa);
  return b;
}

}  // namespace rayprobe::rsa
