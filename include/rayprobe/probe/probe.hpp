#pragma once
/// \file probe/probe.hpp
/// The probe: the record/replay shim at a renderer's query site, whose phase is chosen at run
/// time, so one compiled renderer makes every run of the experiment protocol.
///
///     struct query { ray r; interval t; };                       // what one test needs
///     auto probe = rayprobe::make_probe<query, hit_record>(
///         [](const hit_record& h) { return h.object; },          // what a hit hit
///         [](const hittable* o, const query& q, hit_record& h) { return o->hit(q.r, q.t, h); },
///         [](const query& q) { return rayprobe::fingerprint_of(q.r.dir.x, q.r.dir.y, q.r.dir.z);
///         });
///     ...
///     if (probe.shoot(kind, query{r, {0.001, inf}}, rec,
///                     [&](const query& q, hit_record& h) { return world.hit(q.r, q.t, h); })) ...
///
/// The phases (set by the driver, rayprobe::measure):
///   off     the RSA answers; nothing else (a renderer not being measured)
///   count   the hooks count; the probe ends each query itself (kind, hit) and records the id
///           of the object hit, keyed by (work unit, index in the unit), with the query's
///           fingerprint — the ideal RSA's array
///   time    the RSA answers with every hook switched off at run time (set_hooks_active)
///   time_tests  the RSA answers and the hooks time its intersection tests (test_timing_counts:
///           T_IT by per-call timers), committed per query into the test_ticks counters
///   replay  the RSA is never called: the recorded object gets one test (none for a miss), which
///           fills the hit; `checked` replays compare fingerprints and keep the tests for the
///           batch estimator, `plain` ones make nothing but the test (TR_MIN), `per_call` ones
///           time each test with the cycle counter
/// In every phase the probe counts the queries issued and hit by kind, so the renderer never
/// counts its own. A multi-threaded renderer names the work unit (a tile, a row) a thread is on
/// with unit(); each unit is rendered by one thread at a time, its queries in a fixed order.
///
/// Errors met inside a query (a divergent replay, a unit out of range) do not leave the query:
/// the probe answers "no hit", keeps the first error, and end() throws it — so a renderer's own
/// worker threads never see an exception.

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <vector>

#include "clock.hpp"
#include "counters.hpp"
#include "error.hpp"
#include "hooks.hpp"
#include "recording.hpp"
#include "retime.hpp"
#include "test_timing_counts.hpp"

namespace rayprobe {

/// What a probe does at its query site (see the file comment).
enum class probe_phase : std::uint8_t { off, count, time, replay, time_tests };

/// How a replay makes its single tests.
enum class replay_kind : std::uint8_t {
  checked,  ///< fingerprints compared, tests kept for the batch estimator (untimed)
  plain,    ///< nothing but the recorded object's test: the run that gives TR_MIN
  per_call  ///< each test between two cycle-counter reads (the per-call estimator)
};

/// The fingerprint of a query from its numbers: floating-point values quantised to float,
/// integers (a depth, a kind) as they are.
template <class... T>
std::uint32_t fingerprint_of(const T&... v) {
  static_assert((std::is_arithmetic_v<T> && ...), "fingerprint_of takes numbers");
  fingerprint f;
  auto add = [&f](const auto& x) {
    if constexpr (std::is_floating_point_v<std::decay_t<decltype(x)>>)
      f.add(static_cast<double>(x));
    else
      f.add_int(static_cast<std::uint32_t>(x));
  };
  (add(v), ...);
  return f.value();
}

/// What one run through a probe saw.
struct probe_run {
  counts invariants;           ///< queries issued and hit, by kind (the testing procedure's view)
  std::uint64_t replayed = 0;  ///< single tests made by a replay
  unsigned threads = 0;        ///< threads that made queries (counted runs)
};

namespace detail {
/// The work unit this thread's queries belong to (probe::unit).
inline thread_local std::uint32_t probe_unit = 0;
/// The counted run a thread was last seen in, to count the run's threads.
inline thread_local std::uint64_t probe_seen = 0;
inline std::atomic<std::uint64_t> probe_epochs{0};
}  // namespace detail

/// The probe at one query site (see the file comment). Query: what one intersection test needs
/// (a ray and its interval), copyable. Hit: the renderer's hit record, default-constructible.
/// ObjectOf(const Hit&) gives the object a hit met (a pointer or a handle, hashable); Test(object,
/// const Query&, Hit&) is the renderer's test of one object, filling the hit; Fingerprint(const
/// Query&) gives the query's fingerprint_of.
template <class Query, class Hit, class ObjectOf, class Test, class Fingerprint>
class probe {
 public:
  /// The renderer's object handle.
  using object = std::decay_t<std::invoke_result_t<ObjectOf&, const Hit&>>;
  /// An integral handle is the object's id itself (stable across processes when the renderer's
  /// are); any other handle (a pointer) gets an id in the order the counted run first met it.
  static constexpr bool own_ids = std::is_integral_v<object>;

  probe(ObjectOf object_of, Test test, Fingerprint fingerprint, std::uint32_t units = 1)
      : object_of_(std::move(object_of)),
        test_(std::move(test)),
        fingerprint_(std::move(fingerprint)) {
    set_units(units);
  }
  probe(const probe&) = delete;
  probe& operator=(const probe&) = delete;

  /// The query site: answers query q of the given kind into h by the phase — the RSA (`rsa(q, h)`,
  /// true when it hit), or the recorded object's single test. Returns whether the query hit.
  template <class Rsa>
  bool shoot(query_kind kind, const Query& q, Hit& h, Rsa&& rsa) {
    switch (phase_.load(std::memory_order_relaxed)) {
      case probe_phase::off:
        return static_cast<bool>(rsa(q, h));
      case probe_phase::time:
        return answered(kind, static_cast<bool>(rsa(q, h)));
      case probe_phase::time_tests: {
        test_timing_counts& t = detail::hook_timer();
        t = test_timing_counts{};  // this query's intervals only
        const bool found = static_cast<bool>(rsa(q, h));
        rayprobe::commit(kind, found, t);
        return answered(kind, found);
      }
      case probe_phase::count:
        return counted(kind, q, h, rsa);
      case probe_phase::replay:
        return replayed(kind, q, h);
    }
    return false;
  }

  /// This thread's next queries belong to work unit u (< units()); unit 0 until first called.
  void unit(std::uint32_t u) const { detail::probe_unit = u; }
  /// Number of work units.
  std::uint32_t units() const { return static_cast<std::uint32_t>(units_.size()); }
  /// Sets the number of work units (between runs).
  void set_units(std::uint32_t n) {
    if (n < 1)
      RAYPROBE_THROW(usage_error("rayprobe.probe", "a probe needs at least one work unit"));
    units_ = std::vector<unit_state>(n);
  }

  // -- The driver's side: one run at a time, each begun and ended while no query is open. --

  /// The current phase.
  probe_phase phase() const { return phase_.load(); }
  /// Starts a counted run, which records into a new recording of `info`.
  void begin_count(recording_info info) {
    rec_ = std::make_unique<recording>(std::move(info), units());
    rp_.reset();
    ids_.clear();
    objects_.clear();
    threads_ = 0;
    for (unit_state& s : units_) s.ids = 0;
    epoch_ = ++detail::probe_epochs;
    start(probe_phase::count, hook_mode::count);
  }
  /// Starts a timed run: the RSA answers, every hook off.
  void begin_time() { start(probe_phase::time, hook_mode::off); }
  /// Starts a run that times the RSA's intersection tests by the hooks (T_IT by per-call timers:
  /// the test_ticks, timed_tests, paired_test_ticks and paired_tests counters; see
  /// test_timing_counts.hpp and estimate_test_time()).
  void begin_time_tests() { start(probe_phase::time_tests, hook_mode::time_tests); }
  /// Starts a replay of the last counted run's recording.
  void begin_replay(replay_kind k) {
    if (!rec_) RAYPROBE_THROW(usage_error("rayprobe.probe", "a replay needs a counted run first"));
    rp_ = std::make_unique<replayer>(*rec_);
    replay_ = k;
    if (k == replay_kind::checked)
      for (unit_state& s : units_)
        s.keep.clear();  // their capacity kept: the next checked replay's memory
    start(probe_phase::replay, hook_mode::off);
  }
  /// Starts a replay of `rec`, a recording another process's counted run wrote (a renderer run
  /// once per phase, process.hpp). Only objects with ids of their own (integral handles) can be
  /// found again in another process; the recording must have the probe's number of units.
  void begin_replay(replay_kind k, recording rec) {
    static_assert(own_ids,
                  "a recording of another process needs integral object handles (ids stable across "
                  "processes): give the probe the object's id, not its address");
    if (rec.units() != units())
      RAYPROBE_THROW(
          usage_error("rayprobe.probe", "the recording has " + std::to_string(rec.units()) +
                                            " work units, the probe " + std::to_string(units())));
    std::uint64_t n = 0;  // objects(): the largest recorded id + 1
    for (std::uint32_t u = 0; u < rec.units(); ++u)
      for (const record& r : rec.unit(u))
        n = std::max<std::uint64_t>(n, static_cast<std::uint64_t>(r.id + 1));
    for (unit_state& s : units_) s.ids = 0;
    units_[0].ids = n;
    rec_ = std::make_unique<recording>(std::move(rec));
    begin_replay(k);
  }
  /// Ends the run: what it saw. Throws the first error met inside a query, or a divergence when a
  /// replay did not replay every recorded query. The phase is off afterwards, the hooks on.
  probe_run end() {
    const probe_phase was = phase_.load();
    phase_ = probe_phase::off;
    detail::commit_pending();  // what this thread's hooks counted outside a query stays in this run
    set_hooks_active(true);
    probe_run r;
    for (const unit_state& s : units_) {
      for (auto k : all_query_kinds) {
        r.invariants[issued_counter(k)] += s.issued[index(k)];
        r.invariants[hit_counter(k)] += s.hits[index(k)];
      }
      r.replayed += s.tests;
    }
    r.threads = threads_;
    {
      std::lock_guard<std::mutex> lock(m_);
      if (!error_.empty()) {
        std::string e;
        e.swap(error_);
        RAYPROBE_THROW(divergence_error("rayprobe.probe", e));
      }
    }
    if (was == probe_phase::replay && rp_) rp_->finish();
    return r;
  }

  /// The last counted run's recording (null before one).
  const recording* recorded() const { return rec_.get(); }
  /// Objects the counted run met (with own ids: the largest id met + 1).
  std::size_t objects() const {
    if constexpr (own_ids) {
      std::uint64_t n = 0;
      for (const unit_state& s : units_) n = std::max(n, s.ids);
      return static_cast<std::size_t>(n);
    } else {
      return objects_.size();
    }
  }
  /// Tests kept by the last checked replay.
  std::uint64_t kept_tests() const {
    std::uint64_t n = 0;
    for (const unit_state& s : units_) n += s.keep.size();
    return n;
  }
  /// TMIN_RSA by the batch estimator: the tests kept by the last checked replay, re-timed on
  /// `threads` threads at once, in CPU time summed over them.
  double retime(unsigned threads) const {
    return rayprobe::retime_kept(kept_view(), threads, [this](const kept& k) {
      Hit h;
      return single(handle(k.id), k.q, h);
    });
  }
  /// Cycle-counter ticks inside the last per_call replay's tests, read pairs included.
  std::uint64_t per_call_ticks() const {
    std::uint64_t t = 0;
    for (const unit_state& s : units_) t += s.ticks;
    return t;
  }
  /// TMIN_RSA by the per-call estimator: the last per_call replay's ticks less a calibrated read
  /// pair's cost per test, in seconds (never below 0).
  double per_call_seconds() const {
    std::uint64_t tests = 0;
    for (const unit_state& s : units_) tests += s.tests;
    const double ticks =
        static_cast<double>(per_call_ticks()) - cycle_pair_ticks() * static_cast<double>(tests);
    return (ticks > 0 ? ticks : 0.0) * cycle_clock::seconds_per_tick();
  }
  /// Seconds of one failing test: the kept queries against other objects, keeping the pairs
  /// that miss, re-timed as the batch (0 with fewer than two objects or no such pair).
  double failing_test_seconds() const {
    return rayprobe::failing_test_seconds(
        kept_view(), objects(),
        [this](std::uint32_t other, const kept& t) {
          Hit h;
          return !single(handle(static_cast<std::int32_t>(other)), t.q, h);
        },
        [this](std::uint32_t other, const kept& t) {
          Hit h;
          return single(handle(static_cast<std::int32_t>(other)), t.q, h);
        });
  }

 private:
  struct kept {
    std::int32_t id;
    Query q;
  };
  struct alignas(64) unit_state {  // a cache line of its own: units are rendered by several threads
    std::uint32_t next = 0;        ///< the next query's index in the unit
    std::array<std::uint64_t, query_kind_count> issued{}, hits{};
    std::uint64_t tests = 0, ticks = 0;
    std::uint64_t ids = 0;   ///< own ids: the largest id the unit's counted queries met + 1
    std::vector<kept> keep;  ///< the tests of the last checked replay
  };
  static constexpr std::size_t index(query_kind k) { return static_cast<std::size_t>(k); }
  // The units' kept tests as the re-timing takes them: a vector per unit.
  struct kept_unit {
    const std::vector<kept>* v;
    std::size_t size() const { return v->size(); }
    auto begin() const { return v->begin(); }
    auto end() const { return v->end(); }
  };
  std::vector<kept_unit> kept_view() const {
    std::vector<kept_unit> units;
    for (const unit_state& s : units_) units.push_back(kept_unit{&s.keep});
    return units;
  }

  void start(probe_phase ph, hook_mode hooks) {
    if (phase_.load() != probe_phase::off)
      RAYPROBE_THROW(usage_error("rayprobe.probe", "a run was begun while another was open"));
    for (unit_state& s : units_) {
      s.next = 0;
      s.issued = {};
      s.hits = {};
      s.tests = s.ticks = 0;
    }
    {
      std::lock_guard<std::mutex> lock(m_);
      error_.clear();
    }
    detail::commit_pending();  // this thread's counts made before the run stay out of its window
    set_hook_mode(hooks);
    phase_ = ph;
  }
  std::uint32_t full_fingerprint(query_kind kind, const Query& q) {
    return fingerprint()
        .add_int(static_cast<std::uint32_t>(fingerprint_(q)))
        .add_int(static_cast<std::uint32_t>(kind))
        .value();
  }

  template <class Rsa>
  bool counted(query_kind kind, const Query& q, Hit& h, Rsa& rsa) {
    unit_state* const s = here();
    if (RAYPROBE_UNLIKELY(!s)) return false;
    if (detail::probe_seen != epoch_) {
      detail::probe_seen = epoch_;
      std::lock_guard<std::mutex> lock(m_);
      ++threads_;
    }
    detail::hook_begin(kind);
    const bool found = static_cast<bool>(rsa(q, h));
    detail::end_query(kind, found);
    tally(*s, kind, found);
    const query_key key{detail::probe_unit, s->next++};
#if RAYPROBE_HAS_EXCEPTIONS
    try {
#endif
      rec_->append(key,
                   record{found ? id_of(*s, object_of_(h)) : no_id, full_fingerprint(kind, q)});
#if RAYPROBE_HAS_EXCEPTIONS
    } catch (const std::exception& e) {
      keep_error(e.what());
    }
#endif
    return found;
  }

  bool replayed(query_kind kind, const Query& q, Hit& h) {
    unit_state* const u = here();
    if (RAYPROBE_UNLIKELY(!u)) return false;
    unit_state& s = *u;
    const query_key key{detail::probe_unit, s.next++};
    std::int32_t id = no_id;
#if RAYPROBE_HAS_EXCEPTIONS
    try {
#endif
      id = replay_ == replay_kind::plain ? rp_->next_unchecked(key)
                                         : rp_->next(key, full_fingerprint(kind, q));
#if RAYPROBE_HAS_EXCEPTIONS
    } catch (const std::exception& e) {
      keep_error(e.what());
      return tally(s, kind, false);
    }
#endif
    if (id == no_id) return tally(s, kind, false);
    tally(s, kind, true);
    ++s.tests;
    const object o = handle(id);
    bool met;
    if (replay_ == replay_kind::per_call) {
      const std::uint64_t t0 = cycle_clock::now();
      met = single(o, q, h);
      s.ticks += cycle_clock::now() - t0;
    } else {
      met = single(o, q, h);
    }
    if (replay_ == replay_kind::checked) s.keep.push_back(kept{id, q});
    if (RAYPROBE_UNLIKELY(!met)) lost(key, id);
    return true;
  }

  std::int32_t id_of(unit_state& s, const object& o) {
    if constexpr (own_ids) {
      const auto id = static_cast<std::int32_t>(o);
      if (RAYPROBE_UNLIKELY(id < 0 || static_cast<object>(id) != o))
        bad_id(static_cast<long long>(o));
      s.ids = std::max(s.ids, static_cast<std::uint64_t>(id) + 1);
      return id;
    }
    std::lock_guard<std::mutex> lock(m_);
    auto [it, fresh] = ids_.emplace(o, static_cast<std::int32_t>(objects_.size()));
    if (fresh) objects_.push_back(o);
    return it->second;
  }

  // The renderer's single test, out of line: the replay and the batch's re-timing run the same
  // machine code (inlined into each, one test compiled to loops up to 3x apart in speed).
  RAYPROBE_NOINLINE bool single(const object& o, const Query& q, Hit& h) const {
    return static_cast<bool>(test_(o, q, h));
  }
  // This thread's unit, or null (the error kept for end()) when the unit is out of range.
  unit_state* here() {
    const std::uint32_t u = detail::probe_unit;
    if (RAYPROBE_UNLIKELY(u >= units_.size())) return fail_unit(u), nullptr;
    return &units_[u];
  }
  // Counts a query into its unit's invariants (issued, and hit); returns whether it hit.
  static bool tally(unit_state& s, query_kind kind, bool found) {
    ++s.issued[index(kind)];
    s.hits[index(kind)] += found;
    return found;
  }
  // A query the RSA answered (time phases): counted into this thread's unit.
  bool answered(query_kind kind, bool found) {
    unit_state* const s = here();
    return s ? tally(*s, kind, found) : false;
  }
  object handle(std::int32_t id) const {
    if constexpr (own_ids)
      return static_cast<object>(id);
    else
      return objects_[static_cast<std::size_t>(id)];
  }
  [[noreturn]] RAYPROBE_COLD static void bad_id(long long id) {
    RAYPROBE_THROW(usage_error("rayprobe.probe", "object id " + std::to_string(id) +
                                                     " out of range (ids are 0 to 2^31 - 2)"));
  }
  RAYPROBE_COLD bool fail_unit(std::uint32_t u) {
    keep_error("work unit " + std::to_string(u) + " out of range: the probe has " +
               std::to_string(units_.size()) + " units (set_units)");
    return false;
  }
  RAYPROBE_COLD void lost(const query_key& key, std::int32_t id) {
    keep_error("unit " + std::to_string(key.unit) + ", query " + std::to_string(key.index) +
               ": the recorded object " + std::to_string(id) +
               " is not met again by the replayed query (a changed scene or intersection test)");
  }
  RAYPROBE_COLD void keep_error(const std::string& what) {
    std::lock_guard<std::mutex> lock(m_);
    if (error_.empty()) error_ = what;
  }

  ObjectOf object_of_;
  Test test_;
  Fingerprint fingerprint_;
  std::atomic<probe_phase> phase_{probe_phase::off};
  replay_kind replay_ = replay_kind::checked;
  std::vector<unit_state> units_;
  std::unique_ptr<recording> rec_;
  std::unique_ptr<replayer> rp_;
  std::unordered_map<object, std::int32_t> ids_;
  std::vector<object> objects_;
  std::mutex m_;
  std::string error_;
  unsigned threads_ = 0;
  std::uint64_t epoch_ = 0;
};

/// A probe for queries of type Query into hits of type Hit, from its three callables (see probe).
template <class Query, class Hit, class ObjectOf, class Test, class Fingerprint>
probe<Query, Hit, ObjectOf, Test, Fingerprint> make_probe(ObjectOf object_of, Test test,
                                                          Fingerprint fingerprint,
                                                          std::uint32_t units = 1) {
  return {std::move(object_of), std::move(test), std::move(fingerprint),
          units};  // not moved: made in place
}

}  // namespace rayprobe
