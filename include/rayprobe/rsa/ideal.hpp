#pragma once
/// \file rsa/ideal.hpp
/// The ideal RSA for the testbed (docs/method.md §4): a shooter that records what another shooter
/// answers (run 1), and a shooter that replays the recording with exactly one intersection test per
/// query that hit and none for a miss (run 2), never touching an acceleration structure. The
/// replayer checks every query's fingerprint, and that the recorded object is met again.
///
/// Estimators of TMIN_RSA (the time of the single tests), chosen per replay shooter:
///   none         — no timer in the loop (the run that measures TR_MIN)
///   per-call     — cycle-counter reads around every test, calibrated read-pair overhead subtracted
///   sampled:k    — every k-th test timed, scaled up
///   batch        — the replayed tests kept and re-timed afterwards in tight loops, in CPU time
///                  (a preemption of a shared machine is not the tests' cost), on as many
///                  threads at once as the replay ran on (retime_on), their times summed
/// (the whole-run difference is two runs — with and without the tests — and lives with the caller).

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "../probe/clock.hpp"
#include "../probe/counters.hpp"
#include "../probe/error.hpp"
#include "../probe/recording.hpp"
#include "../probe/retime.hpp"
#include "../scene/prepared.hpp"
#include "shooter.hpp"

namespace rayprobe::rsa {

/// The fingerprint of a query: its ray (quantised to float) and its kind.
inline std::uint32_t query_fingerprint(const ray& r, query_kind kind) {
  const double v[8] = {r.origin.x, r.origin.y, r.origin.z, r.dir.x,
                       r.dir.y,    r.dir.z,    r.tmin,     r.tmax};
  return rayprobe::fingerprint().add8(v).add_int(static_cast<std::uint32_t>(kind)).value();
}

/// The ideal RSA's single test of object id: the one function every replay and every re-timing of
/// the replayed tests calls, out of line, so that they time the same machine code. Inlined into
/// each caller, the same tests compiled to loops up to 3x apart in speed (gears:4's kept tests
/// re-timed in 50 or in 160 ms by call site alone), which made TMIN_RSA depend on whether the batch
/// was re-timed on one thread or on two.
RAYPROBE_NOINLINE inline bool single_test(const scene::prepared_scene& s, std::uint32_t id,
                                          const ray& r, hit& out) {
  return s.intersect(id, r, out);
}
/// The same for an any-hit (shadow) query.
RAYPROBE_NOINLINE inline bool single_occlusion_test(const scene::prepared_scene& s,
                                                    std::uint32_t id, const ray& r) {
  return s.occludes(id, r);
}

/// Bytes of the hit payload a recording keeps per query when the replay must return the recorded
/// hit (t, geometric and shading normal as doubles).
inline constexpr std::uint32_t hit_payload_bytes = 7 * sizeof(double);

namespace detail {
inline void pack_hit(const hit& h, unsigned char* out) {
  const double v[7] = {h.t,
                       h.geometric_normal.x,
                       h.geometric_normal.y,
                       h.geometric_normal.z,
                       h.shading_normal.x,
                       h.shading_normal.y,
                       h.shading_normal.z};
  std::memcpy(out, v, sizeof v);
}
inline hit unpack_hit(const unsigned char* in) {
  double v[7];
  std::memcpy(v, in, sizeof v);
  hit h;
  h.t = v[0];
  h.geometric_normal = {v[1], v[2], v[3]};
  h.shading_normal = {v[4], v[5], v[6]};
  return h;
}
}  // namespace detail

/// Run 1: answers with another shooter and records each answer (and, if the recording has a
/// payload, the hit).
///
/// An any-hit query may be answered by any occluder, and RSAs meet different ones first; their
/// single tests then cost differently, and TMIN_RSA would depend on the RSA. With `nearest`, an
/// occluded query records (and answers) instead the nearest object on its ray, found by a
/// closest-hit query of `nearest` — the occluder every correct RSA agrees on. `nearest` must be an
/// uncounted shooter (a counted run's counts must not see its queries). Where it finds nothing
/// (a grazing ray that one test meets and the other misses), the occluder found is kept and
/// counted (unconfirmed_occluders()).
class recording_shooter final : public shooter {
 public:
  recording_shooter(std::shared_ptr<const shooter> inner, rayprobe::recording& rec,
                    std::shared_ptr<const shooter> nearest = nullptr)
      : inner_(std::move(inner)), rec_(rec), nearest_(std::move(nearest)) {
    const std::uint32_t p = rec.info().payload_bytes;
    if (p != 0 && p != hit_payload_bytes)
      RAYPROBE_THROW(
          usage_error("rayprobe.record", "a testbed recording holds no payload or a hit (" +
                                             std::to_string(hit_payload_bytes) + " bytes)"));
  }
  closest_hit closest(const ray& r, query_kind kind, const query_key& key) const override {
    const closest_hit h = inner_->closest(r, kind, key);
    const rayprobe::record rec{h.found() ? static_cast<std::int32_t>(h.id) : rayprobe::no_id,
                               query_fingerprint(r, kind)};
    if (rec_.info().payload_bytes) {
      unsigned char p[hit_payload_bytes] = {};
      if (h.found()) detail::pack_hit(h.hit, p);
      rec_.append(key, rec, p);
    } else {
      rec_.append(key, rec);
    }
    return h;
  }
  std::uint32_t occluded(const ray& r, query_kind kind, const query_key& key) const override {
    std::uint32_t id = inner_->occluded(r, kind, key);
    if (nearest_ && id != no_object) {
      const closest_hit h = nearest_->closest(r, kind, key);
      if (h.found())
        id = h.id;
      else
        unconfirmed_.fetch_add(1, std::memory_order_relaxed);
    }
    const rayprobe::record rec{id != no_object ? static_cast<std::int32_t>(id) : rayprobe::no_id,
                               query_fingerprint(r, kind)};
    if (rec_.info().payload_bytes) {
      unsigned char p[hit_payload_bytes] = {};
      rec_.append(key, rec, p);
    } else {
      rec_.append(key, rec);
    }
    return id;
  }
  std::string name() const override { return inner_->name() + "+record"; }
  /// Occluded queries on whose ray `nearest` found no object (their own occluder is recorded).
  std::uint64_t unconfirmed_occluders() const { return unconfirmed_.load(); }

 private:
  std::shared_ptr<const shooter> inner_;
  rayprobe::recording& rec_;
  std::shared_ptr<const shooter> nearest_;
  mutable std::atomic<std::uint64_t> unconfirmed_{0};
};

/// How a replay shooter times its single tests.
struct replay_timing {
  enum class kind { none, per_call, sampled, batch, skip } how = kind::none;
  std::uint32_t every = 16;  ///< sampling period for `sampled`
  /// Parses "none", "per-call", "sampled:K", "batch", and "skip" (no test at all: the recorded
  /// answer is returned; the second run of the whole-run difference, which needs hit payloads).
  static replay_timing parse(const std::string& s) {
    replay_timing t;
    if (s == "none")
      t.how = kind::none;
    else if (s == "skip")
      t.how = kind::skip;
    else if (s == "per-call")
      t.how = kind::per_call;
    else if (s == "batch")
      t.how = kind::batch;
    else if (s.rfind("sampled:", 0) == 0) {
      t.how = kind::sampled;
      const std::string k = s.substr(8);
      char* end = nullptr;
      const unsigned long v = std::strtoul(k.c_str(), &end, 10);
      if (k.empty() || *end || v < 1 || v > 1000000)
        RAYPROBE_THROW(usage_error(
            "rayprobe.replay",
            "bad sampling period in '" + s + "' (expected sampled:K, 1 <= K <= 1000000)"));
      t.every = static_cast<std::uint32_t>(v);
    } else {
      RAYPROBE_THROW(usage_error(
          "rayprobe.replay",
          "unknown estimator '" + s + "' (expected none, per-call, sampled:K or batch)"));
    }
    return t;
  }
  /// The estimator's name for reports.
  std::string name() const {
    switch (how) {
      case kind::none:
        return "none";
      case kind::per_call:
        return "per-call";
      case kind::sampled:
        return "sampled:" + std::to_string(every);
      case kind::batch:
        return "batch";
      case kind::skip:
        return "skip";
    }
    return "?";
  }
};

/// Run 2: the ideal RSA. Reads each query's recorded id, checks the fingerprint, and performs one
/// test on that object (none for a miss). With `return_recorded`, returns the recorded hit
/// instead of the test's (for answers another RSA computed with other rounding), still paying for
/// the test. Each work unit is replayed by one thread at a time.
class replay_shooter final : public shooter {
 public:
  /// A test kept by the batch estimator: the object, whether it was an any-hit test, the ray.
  struct kept_test {
    std::uint32_t id;
    bool any;
    ray r;
  };
  /// Where the batch estimator keeps its tests, one vector per unit.
  using kept_storage = std::vector<std::vector<kept_test>>;

  /// `check`: compare every query's fingerprint with the recording (costs a hash per query, so
  /// timed replays that follow a checked one may turn it off; unit and index order are always
  /// checked). `storage`: where the batch estimator keeps its tests (cleared, its capacity kept),
  /// so that successive replays re-time their tests in the same memory; null: storage of its own.
  replay_shooter(std::shared_ptr<const scene::prepared_scene> scene, rayprobe::replayer& rp,
                 replay_timing timing = {}, bool return_recorded = false, std::uint32_t units = 0,
                 bool check = true, kept_storage* storage = nullptr)
      : scene_(std::move(scene)),
        rp_(rp),
        timing_(timing),
        recorded_(return_recorded),
        check_(check),
        plain_(timing.how == replay_timing::kind::none && !return_recorded),
        batch_(storage ? *storage : own_) {
    batch_.resize(units);
    for (auto& b : batch_) b.clear();
    if (timing_.how == replay_timing::kind::per_call || timing_.how == replay_timing::kind::sampled)
      overhead_ = cycle_pair_ticks();
  }
  replay_shooter(const replay_shooter&) = delete;
  replay_shooter& operator=(const replay_shooter&) = delete;

  closest_hit closest(const ray& r, query_kind kind, const query_key& key) const override {
    closest_hit h;
    const std::int32_t id = recorded_id(r, kind, key);
    if (id < 0) return h;
    h.id = static_cast<std::uint32_t>(id);
    if (RAYPROBE_LIKELY(plain_)) {  // the replay that gives TR_MIN: nothing but the test
      if (RAYPROBE_UNLIKELY(!single_test(*scene_, h.id, r, h.hit))) lost(key, h.id);
    } else {
      closest_other(r, key, h);
    }
    return h;
  }

  std::uint32_t occluded(const ray& r, query_kind kind, const query_key& key) const override {
    const std::int32_t id = recorded_id(r, kind, key);
    if (id < 0) return no_object;
    const auto oid = static_cast<std::uint32_t>(id);
    if (RAYPROBE_LIKELY(plain_)) {
      if (RAYPROBE_UNLIKELY(!single_occlusion_test(*scene_, oid, r))) lost(key, oid);
      return oid;
    }
    if (timing_.how == replay_timing::kind::skip) return oid;
    bool ok;
    if (timing_.how == replay_timing::kind::none)
      ok = single_occlusion_test(*scene_, oid, r);
    else
      ok = timed(
          key, r, oid, [&] { return single_occlusion_test(*scene_, oid, r); }, true);
    if (RAYPROBE_UNLIKELY(!ok) && !recorded_) lost(key, oid);
    return oid;
  }

  std::string name() const override { return "ideal"; }

  /// Seconds of the single tests by this shooter's estimator, over everything replayed since the
  /// last reset(); the per-call and sampled figures come from this thread's and ended threads'
  /// counters, so call it after the replay's threads have finished.
  double tmin_seconds() const {
    const double spt = cycle_clock::seconds_per_tick();
    switch (timing_.how) {
      case replay_timing::kind::none:
      case replay_timing::kind::skip:
        return 0;
      case replay_timing::kind::per_call:
      case replay_timing::kind::sampled: {
        const counts c = rayprobe::totals() - base_;
        const double timed = static_cast<double>(c[counter::timed_tests]);
        const double ticks =
            std::max(0.0, static_cast<double>(c[counter::test_ticks]) - timed * overhead_);
        const double calls = static_cast<double>(calls_.load());
        if (timed == 0 && calls > 0)
          RAYPROBE_THROW(usage_error(
              "rayprobe.replay",
              timing_.name() + " timed none of " + std::to_string(calls_.load()) + " tests"));
        return timed > 0 ? ticks * spt * (calls / timed) : 0.0;
      }
      case replay_timing::kind::batch:
        return retime_batch();
    }
    return 0;
  }
  /// Tests timed one by one since the last reset() (per-call and sampled), and tests made.
  std::uint64_t timed_tests() const { return (rayprobe::totals() - base_)[counter::timed_tests]; }
  std::uint64_t tests_made() const { return calls_.load(); }
  /// Starts a new measurement.
  void reset() {
    base_ = rayprobe::totals();
    calls_ = 0;
    for (auto& b : batch_) b.clear();
  }
  /// The calibrated cost of one pair of cycle-counter reads, in ticks.
  double overhead_ticks() const { return overhead_; }
  const replay_timing& timing() const { return timing_; }

  /// The tests kept by the batch estimator, per unit.
  const kept_storage& kept() const { return batch_; }
  /// The batch estimator re-times on this many threads at once (the replay's thread count).
  void retime_on(unsigned threads) { retime_threads_ = threads; }

 private:
  using item = kept_test;

  // The recorded id; the checked replay (untimed) hashes the query out of line, so the timed
  // replays' path keeps few registers.
  std::int32_t recorded_id(const ray& r, query_kind kind, const query_key& key) const {
    if (RAYPROBE_UNLIKELY(check_)) return checked_id(r, kind, key);
    return rp_.next_unchecked(key);
  }
  RAYPROBE_NOINLINE std::int32_t checked_id(const ray& r, query_kind kind,
                                            const query_key& key) const {
    return rp_.next(key, query_fingerprint(r, kind));
  }
  // A closest-hit replay with a timer, without a test, or returning the recorded hit.
  void closest_other(const ray& r, const query_key& key, closest_hit& h) const {
    if (timing_.how == replay_timing::kind::skip) {
      const unsigned char* p = rp_.payload(key);
      if (!p)
        RAYPROBE_THROW(usage_error("rayprobe.replay",
                                   "a replay without tests needs a recording with hit payloads"));
      h.hit = detail::unpack_hit(p);
      return;
    }
    bool ok;
    if (timing_.how == replay_timing::kind::none) {
      ok = single_test(*scene_, h.id, r, h.hit);
    } else {
      ok = timed(key, r, h.id, [&] { return single_test(*scene_, h.id, r, h.hit); });
    }
    if (RAYPROBE_UNLIKELY(!ok) && !recorded_) lost(key, h.id);
    if (recorded_) {
      const unsigned char* p = rp_.payload(key);
      if (!p)
        RAYPROBE_THROW(
            usage_error("rayprobe.replay", "return_recorded needs a recording with hit payloads"));
      h.hit = detail::unpack_hit(p);
    }
  }

  template <class Test>
  bool timed(const query_key& key, const ray& r, std::uint32_t id, Test&& test,
             bool any = false) const {
    switch (timing_.how) {
      case replay_timing::kind::per_call:
        return per_call(test);
      case replay_timing::kind::sampled: {
        // Calls 0, K, 2K, ... of this shooter are timed: a replay with a test times at least one.
        const std::uint64_t n = calls_.fetch_add(1, std::memory_order_relaxed);
        if (n % timing_.every != 0) return test();
        return per_call(test, false);
      }
      case replay_timing::kind::batch: {
        if (key.unit >= batch_.size())
          RAYPROBE_THROW(usage_error("rayprobe.replay", "batch timing needs the number of units"));
        batch_[key.unit].push_back(item{id, any, r});
        return test();
      }
      default:
        return test();
    }
  }
  template <class Test>
  bool per_call(Test&& test, bool count_call = true) const {
    if (count_call) calls_.fetch_add(1, std::memory_order_relaxed);
    const std::uint64_t t0 = cycle_clock::now();
    const bool ok = test();
    const std::uint64_t t1 = cycle_clock::now();
    rayprobe::detail::thread_block& b = rayprobe::detail::this_thread_block();
    b.add(counter::test_ticks, t1 - t0);
    b.add(counter::timed_tests, 1);
    return ok;
  }
  double retime_batch() const {
    return rayprobe::retime_kept(batch_, retime_threads_, [this](const item& it) {
      if (it.any) return single_occlusion_test(*scene_, it.id, it.r);
      hit h;
      return single_test(*scene_, it.id, it.r, h);
    });
  }
  [[noreturn]] RAYPROBE_COLD void lost(const query_key& key, std::uint32_t id) const {
    RAYPROBE_THROW(divergence_error(
        "rayprobe.replay",
        "unit " + std::to_string(key.unit) + ", query " + std::to_string(key.index) +
            ": the recorded object " + std::to_string(id) +
            " is not met by the replayed ray (another scene or a changed intersection test)"));
  }

  std::shared_ptr<const scene::prepared_scene> scene_;
  rayprobe::replayer& rp_;
  replay_timing timing_;
  bool recorded_;
  bool check_;
  bool plain_;  ///< no timer, a test, the test's own hit: the replay that gives TR_MIN
  double overhead_ = 0;
  counts base_ = rayprobe::totals();
  mutable std::atomic<std::uint64_t> calls_{0};
  kept_storage own_;
  kept_storage& batch_;  ///< own_ or the caller's storage
  unsigned retime_threads_ = 1;
};

}  // namespace rayprobe::rsa
