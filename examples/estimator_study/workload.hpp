#pragma once
/// \file examples/estimator_study/workload.hpp
/// A controlled workload for the estimator study: a synthetic testing procedure, a synthetic RSA
/// and a synthetic intersection test whose costs are known, so every estimator of TMIN_RSA and
/// T_IT can be compared with the truth.
///
/// Every cost is a chain of dependent 64-bit multiply-adds (spin): its time is the multiplier's
/// latency times the iterations, with no memory traffic, so it is the same inside the run and in
/// a calibration loop. The whole run is one dependency chain (each test's input is the
/// application's output and the other way round), so out-of-order execution cannot hide a test
/// behind independent application work: the marginal cost of a test is its calibrated cost.
///
/// The estimators follow the replay shooter of rsa/ideal.hpp (same names, parsed by
/// rsa::replay_timing; the same read-pair overhead, taken from a replay_shooter; the same counters
/// for the per-call ticks; timer.hpp's sampling_timer for sampled:K) and the cost model and
/// whole-run difference of tp/experiment.hpp; the runs go through protocol.hpp's run_experiment,
/// so the flags and undefined figures are the toolkit's own.

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <rayprobe/method/protocol.hpp>
#include <rayprobe/probe/clock.hpp>
#include <rayprobe/probe/counters.hpp>
#include <rayprobe/probe/recording.hpp>
#include <rayprobe/probe/timer.hpp>
#include <rayprobe/rsa/ideal.hpp>
#include <rayprobe/scene/prepared.hpp>

#if defined(__linux__)
#include <pthread.h>
#include <sched.h>
#endif

namespace rayprobe::study {

#if defined(__GNUC__)
#define RAYPROBE_STUDY_NOINLINE __attribute__((noinline))
#else
#define RAYPROBE_STUDY_NOINLINE
#endif

/// n dependent multiply-adds on x: a cost of n times the multiplier's latency.
RAYPROBE_STUDY_NOINLINE inline std::uint64_t spin(std::uint32_t n, std::uint64_t x) {
  for (std::uint32_t i = 0; i < n; ++i) {
    x = x * 6364136223846793005ull + 1442695040888963407ull;
#if defined(__GNUC__)
    asm volatile("" : "+r"(x));
#endif
  }
  return x;
}

/// The parameters of one regime: queries, hit rate and the cost of each kind of work, in spin
/// iterations.
struct workload {
  std::string name = "baseline";
  std::uint32_t queries = 200000;  ///< NRAYS
  double hit_rate = 0.5;           ///< rSI
  std::uint32_t app = 60;          ///< application work per query (TAPP)
  std::uint32_t test = 40;         ///< a successful test (C_succ)
  std::uint32_t fail = 20;         ///< a failing test (C_fail)
  std::uint32_t failing = 3;       ///< failing tests per query of the synthetic RSA
  std::uint32_t steps = 30;      ///< traversal work per query of the synthetic RSA (one step each)
  std::uint32_t objects = 4096;  ///< N
  bool noise = false;            ///< a competing busy thread on the same core
  /// Threads of every run: the queries are cut into this many work units, one thread each.
  unsigned threads = 1;
  /// Every run timed in CPU time summed over its threads (the toolkit's default time base)
  /// instead of the wall clock of the study's first measurements.
  bool cpu_base = false;
};

/// How far the Y figures the protocol gives on a workload may lie from the truth: a loaded
/// two-core machine's noise (measured up to 29% on one of six runs of 3 repeats at load 6); a
/// figure on a mixed time base (off by the thread count, a factor of 2) is far outside.
inline constexpr double y_tolerance = 1.0 / 3.0;

/// Runs fn(unit, first, last) over w.threads work units of the queries [0, w.queries), each unit
/// on a thread of its own (unit 0 on the caller's); returns the CPU seconds summed over them.
template <class Fn>
double over_units(const workload& w, Fn&& fn) {
  const unsigned n = std::max(1u, w.threads);
  std::vector<double> cpu(n, 0.0);
  auto unit = [&](unsigned u) {
    stopwatch<thread_cpu_clock> c;
    fn(u, static_cast<std::uint32_t>(std::uint64_t{w.queries} * u / n),
       static_cast<std::uint32_t>(std::uint64_t{w.queries} * (u + 1) / n));
    cpu[u] = c.seconds();
  };
  std::vector<std::thread> pool;
  for (unsigned u = 1; u < n; ++u) pool.emplace_back(unit, u);
  unit(0);
  for (std::thread& t : pool) t.join();
  double sum = 0;
  for (double c : cpu) sum += c;
  return sum;
}

namespace detail {
inline std::uint64_t mix(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
inline std::uint32_t query_fp(std::uint32_t i) {
  return rayprobe::fingerprint().add_int(i).value();
}
/// Where results go so the work that made them is not optimised away.
inline volatile std::uint64_t sink = 0;
}  // namespace detail

/// Whether query i hits (deterministic).
inline bool hits(const workload& w, std::uint32_t i) {
  return static_cast<double>(detail::mix(i) >> 11) * 0x1.0p-53 < w.hit_rate;
}
/// The object query i hits.
inline std::uint32_t object_of(const workload& w, std::uint32_t i) {
  return static_cast<std::uint32_t>(detail::mix(i ^ 0x5bd1e995u) %
                                    std::max<std::uint32_t>(1, w.objects));
}

/// One query of the synthetic RSA: traversal, the failing tests, and the successful test if it
/// hits; counted into c (query_counts or no_counts).
template <class Counts>
std::uint64_t rsa_query(const workload& w, std::uint32_t i, std::uint64_t x, Counts& c, bool& hit) {
  x = spin(w.steps, x);
  for (std::uint32_t s = 0; s < w.steps; ++s) c.inner();
  for (std::uint32_t f = 0; f < w.failing; ++f) {
    x = spin(w.fail, x);
    c.test(false);
  }
  hit = hits(w, i);
  if (hit) {
    x = spin(w.test, x);
    c.test(true);
  }
  return x;
}

/// Seconds per call of spin(n) in a dependent chain of `calls` calls: the cheapest of `passes`,
/// in the thread's CPU time (a shared machine's preemptions are not the test's cost).
inline double calibrate(std::uint32_t n, std::uint32_t calls = 200000, int passes = 7) {
  double best = 0;
  std::uint64_t x = 1;
  for (int p = 0; p < passes; ++p) {
    stopwatch<thread_cpu_clock> w;
    for (std::uint32_t i = 0; i < calls; ++i) x = spin(n, x);
    const double s = w.seconds() / calls;
    if (p == 0 || s < best) best = s;
  }
  detail::sink = x;
  return best;
}

/// The true costs of a regime, from calibrated per-call costs.
struct truth {
  double c_succ = 0, c_fail = 0;  ///< seconds per successful / failing test
  std::uint64_t hits = 0;         ///< queries that hit (tests of the ideal RSA)
  std::uint64_t n_succ = 0, n_fail = 0;
  double TMIN_RSA = 0;            ///< hits · c_succ
  double T_IT = 0;                ///< n_succ · c_succ + n_fail · c_fail
  double c_app = 0, c_steps = 0;  ///< seconds of one query's application work and traversal
  double TAPP = 0;                ///< queries · c_app
  double RSA = 0;                 ///< TR − TAPP: queries · c_steps + T_IT
  double YAPP() const { return TAPP / TMIN_RSA; }
  double YRUN() const { return RSA / TMIN_RSA; }
  double YRAT() const { return T_IT / RSA; }
};

/// The truth of workload w.
inline truth true_costs(const workload& w) {
  truth t;
  t.c_succ = calibrate(w.test);
  t.c_fail = calibrate(w.fail);
  for (std::uint32_t i = 0; i < w.queries; ++i) t.hits += hits(w, i);
  t.n_succ = t.hits;
  t.n_fail = static_cast<std::uint64_t>(w.failing) * w.queries;
  t.TMIN_RSA = static_cast<double>(t.hits) * t.c_succ;
  t.T_IT = static_cast<double>(t.n_succ) * t.c_succ + static_cast<double>(t.n_fail) * t.c_fail;
  t.c_app = calibrate(w.app);
  t.c_steps = calibrate(w.steps);
  t.TAPP = static_cast<double>(w.queries) * t.c_app;
  t.RSA = static_cast<double>(w.queries) * t.c_steps + t.T_IT;
  return t;
}

/// The calibrated cost of a pair of cycle-counter reads, in ticks, as the replay shooter of
/// rsa/ideal.hpp subtracts it.
inline double pair_overhead_ticks() { return cycle_pair_ticks(); }

/// A cycle-counter read fenced on both sides (x86 lfence), so it waits for the instructions
/// before it to complete and the ones after it to wait: what a per-call timer of latency-bound
/// tests needs. Elsewhere the plain cycle counter.
inline std::uint64_t fenced_cycles() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_lfence();
  const std::uint64_t t = __rdtsc();
  _mm_lfence();
  return t;
#else
  return cycle_clock::now();
#endif
}

/// The median cost of a pair of fenced reads, in ticks.
inline double fenced_pair_overhead_ticks() {
  static const double v = [] {
    std::vector<std::uint64_t> d;
    for (int i = 0; i < 20001; ++i) {
      const std::uint64_t t0 = fenced_cycles();
      const std::uint64_t t1 = fenced_cycles();
      d.push_back(t1 - t0);
    }
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    return static_cast<double>(d[d.size() / 2]);
  }();
  return v;
}

/// What one replay run gives.
struct replay_run {
  double seconds = 0;  ///< wall time of the run
  double cpu_seconds =
      0;            ///< CPU time of the run summed over its threads, batch re-timing included
  double tmin = 0;  ///< TMIN_RSA by the estimator (0 for none and skip)
  double retime_seconds = 0;        ///< wall time of the batch re-timing (batch only)
  std::vector<std::uint32_t> kept;  ///< the replayed tests' objects (batch only)
  std::uint64_t sink = 0;
};

/// Replays the recording of w with estimator `how` (none, skip, per-call, sampled:K, batch);
/// `fenced`: per-call with fenced reads; `cpu`: batch re-timed in the thread's CPU time (variants
/// the study proposes, not in rsa/ideal.hpp).
inline replay_run replay(const workload& w, const recording& rec, const rsa::replay_timing& how,
                         bool check = false, bool fenced = false, bool cpu_retime = false) {
  using kind = rsa::replay_timing::kind;
  replay_run out;
  replayer rp(rec);
  const double ovh = fenced ? fenced_pair_overhead_ticks()
                     : (how.how == kind::per_call || how.how == kind::sampled)
                         ? pair_overhead_ticks()
                         : 0;
  const unsigned n = std::max(1u, w.threads);
  std::vector<sampling_timer<cycle_clock>> samplers(
      n, sampling_timer<cycle_clock>(how.how == kind::sampled ? how.every : 1));
  std::vector<std::vector<std::uint32_t>> kept(n);
  std::vector<std::uint64_t> xs(n, 12345);
  std::atomic<std::uint64_t> calls{0};
  const counts base = rayprobe::totals();
  stopwatch<steady_clock> wall;
  out.cpu_seconds = over_units(w, [&](unsigned u, std::uint32_t first, std::uint32_t last) {
    rayprobe::detail::thread_block& block = rayprobe::detail::this_thread_block();
    sampling_timer<cycle_clock>& sampler = samplers[u];
    std::uint64_t x = xs[u];
    for (std::uint32_t i = first; i < last; ++i) {
      x = spin(w.app, x);
      const query_key key{u, i - first};
      const std::int32_t id = check ? rp.next(key, detail::query_fp(i)) : rp.next_unchecked(key);
      if (id < 0) continue;
      switch (how.how) {
        case kind::none:
          x = spin(w.test, x);
          break;
        case kind::skip:
          x += static_cast<std::uint64_t>(id);
          break;  // the recorded answer
        case kind::per_call: {
          calls.fetch_add(1, std::memory_order_relaxed);
          const std::uint64_t t0 = fenced ? fenced_cycles() : cycle_clock::now();
          x = spin(w.test, x);
          const std::uint64_t t1 = fenced ? fenced_cycles() : cycle_clock::now();
          block.add(counter::test_ticks, t1 - t0);
          block.add(counter::timed_tests, 1);
          break;
        }
        case kind::sampled:
          x = sampler([&] { return spin(w.test, x); });
          break;
        case kind::batch:
          kept[u].push_back(static_cast<std::uint32_t>(id));
          x = spin(w.test, x);
          break;
      }
    }
    xs[u] = x;
  });
  std::uint64_t x = 0;
  for (std::uint64_t v : xs) x ^= v;
  for (const auto& k : kept) out.kept.insert(out.kept.end(), k.begin(), k.end());
  out.seconds = wall.seconds();
  const double run_cpu = out.cpu_seconds;
  stopwatch<thread_cpu_clock> after;  // the caller's CPU time after the units: the re-timing
  rp.finish();
  const double spt = cycle_clock::seconds_per_tick();
  if (how.how == kind::per_call) {
    const counts c = rayprobe::totals() - base;
    const double timed = static_cast<double>(c[counter::timed_tests]);
    const double ticks = std::max(0.0, static_cast<double>(c[counter::test_ticks]) - timed * ovh);
    out.tmin = timed > 0 ? ticks * spt * (static_cast<double>(calls.load()) / timed) : 0.0;
  } else if (how.how == kind::sampled) {
    for (const auto& sampler : samplers) {
      const time_estimate e = sampler.estimate();
      out.tmin +=
          e.sampled ? std::max(0.0, e.seconds - static_cast<double>(e.calls) * ovh * spt) : 0.0;
    }
  } else if (how.how == kind::batch) {  // the fastest of three passes over the kept tests
    // batch:cpu repeats the batch inside a pass until 1 ms of CPU time has passed, so the CPU
    // clock's read cost (a system call) stays small against it. Each unit's tests are re-timed
    // by a thread of their own, all at once (as rsa/ideal.hpp re-times on the replay's thread
    // count), their times summed.
    stopwatch<steady_clock> all;
    std::vector<double> best(n, 0.0);
    std::vector<std::uint64_t> ys(n, x);
    auto retime = [&](unsigned u) {
      for (int pass = 0; pass < 3 && !kept[u].empty(); ++pass) {
        std::uint64_t y = ys[u], rounds = 0;
        const std::uint64_t t0 = cpu_retime ? thread_cpu_clock::now() : steady_clock::now();
        std::uint64_t t1 = t0;
        do {
          for (std::uint32_t id : kept[u]) y = spin(w.test, y + id);
          ++rounds;
          t1 = cpu_retime ? thread_cpu_clock::now() : steady_clock::now();
        } while (cpu_retime && t1 - t0 < 1000000);
        const double sec = static_cast<double>(t1 - t0) * 1e-9 / static_cast<double>(rounds);
        if (pass == 0 || sec < best[u]) best[u] = sec;
        ys[u] = y;
      }
    };
    over_units(w, [&](unsigned u, std::uint32_t, std::uint32_t) { retime(u); });
    for (unsigned u = 0; u < n; ++u) {
      out.tmin += best[u];
      x ^= ys[u];
    }
    out.retime_seconds = all.seconds();
  }
  out.cpu_seconds = run_cpu + after.seconds();
  out.sink = x;
  return out;
}

/// Seconds per failing test re-timed in a batch (tp/experiment.hpp's C_fail): up to 200000
/// failing tests, the fastest of three passes (in the thread's CPU time with `cpu`).
inline double failing_test_seconds(const workload& w, std::uint64_t n_fail, bool cpu = false) {
  const auto n = static_cast<std::uint32_t>(std::min<std::uint64_t>(n_fail, 200000));
  if (n == 0) return 0;
  double best = 0;
  std::uint64_t x = 7;
  for (int pass = 0; pass < 3; ++pass) {
    stopwatch<steady_clock> s;
    stopwatch<thread_cpu_clock> c;
    std::uint64_t rounds = 0;
    do {
      for (std::uint32_t i = 0; i < n; ++i) x = spin(w.fail, x + i);
      ++rounds;
    } while (cpu && c.seconds() < 1e-3);  // in CPU time, passes of at least 1 ms
    const double t = (cpu ? c.seconds() : s.seconds()) / static_cast<double>(rounds);
    if (pass == 0 || t < best) best = t;
  }
  detail::sink = x;
  return best / n;
}

/// A busy thread on the calling thread's core while it lives (Linux; elsewhere on any core).
class competitor {
 public:
  competitor() {
#if defined(__linux__)
    const int cpu = sched_getcpu();
    CPU_ZERO(&set_);
    CPU_SET(cpu >= 0 ? cpu : 0, &set_);
    pthread_getaffinity_np(pthread_self(), sizeof old_, &old_);
    pthread_setaffinity_np(pthread_self(), sizeof set_, &set_);
#endif
    thread_ = std::thread([this] {
#if defined(__linux__)
      pthread_setaffinity_np(pthread_self(), sizeof set_, &set_);
#endif
      std::uint64_t x = 1;
      while (!stop_.load(std::memory_order_relaxed)) x = spin(1000, x);
      sink_ = x;
    });
  }
  ~competitor() {
    stop_ = true;
    thread_.join();
#if defined(__linux__)
    pthread_setaffinity_np(pthread_self(), sizeof old_, &old_);
#endif
  }
  competitor(const competitor&) = delete;
  competitor& operator=(const competitor&) = delete;

 private:
#if defined(__linux__)
  cpu_set_t set_, old_;
#endif
  std::atomic<bool> stop_{false};
  std::thread thread_;
  volatile std::uint64_t sink_ = 0;
};

/// Per repeat, in the thread's CPU time: the bare replay, the extra time the estimate needed, the
/// timed run; and the cost model's T_IT.
struct estimator_costs {
  std::vector<double> bare;   ///< TR_MIN runs (no timer)
  std::vector<double> extra;  ///< the estimate's runs minus the bare run (difference: the skip run)
  std::vector<double> TR;     ///< timed runs
  std::vector<double> T_IT;   ///< the cost model's T_IT per repeat
};

/// One regime × estimator through protocol.hpp's run_experiment: the row, and the costs.
struct study_result {
  minimum_test_output row;
  estimator_costs costs;
};

/// Runs the protocol on workload w with a TMIN_RSA estimator (per-call, sampled:K, batch or
/// difference) and `repeats` repeats. Variants the toolkit does not have, to test proposed
/// fixes: "per-call:fenced" (fenced reads), "difference:cpu" (TR, TR_MIN and the difference in
/// the thread's CPU time instead of wall time) and "batch:cpu" (the re-timing and C_fail in the
/// thread's CPU time, in passes of at least 1 ms). "batch" is the wall-clock re-timing of
/// rsa/ideal.hpp as the study first measured it.
inline study_result run(const workload& w, const std::string& estimator, int repeats,
                        double max_cv = 0.05) {
  const bool cpu = estimator == "difference:cpu" || w.cpu_base;
  const bool batch_cpu = estimator == "batch:cpu";
  const bool difference = estimator == "difference" || cpu;
  const bool fenced = estimator == "per-call:fenced";
  const rsa::replay_timing timing = rsa::replay_timing::parse(difference  ? "skip"
                                                              : fenced    ? "per-call"
                                                              : batch_cpu ? "batch"
                                                                          : estimator);
  recording rec({w.name, 0, "synthetic", 0}, std::max(1u, w.threads));
  study_result out;
  experiment e;
  e.scene = w.name;
  e.rsa = "synthetic";
  e.objects = w.objects;
  e.census = census{0, w.objects, 0, w.objects};
  e.TB = {0.0};
  e.TMIN_estimator = estimator;
  if (cpu) e.TR_estimator = "thread-cpu";
  e.T_IT_estimator = "cost-model";
  std::uint64_t replayed = 0;
  double c_fail = -1;
  std::uint64_t sink = 0;
  e.counted_run = [&] {
    counts inv;
    std::atomic<std::uint64_t> hits{0}, xs{0};
    over_units(w, [&](unsigned u, std::uint32_t first, std::uint32_t last) {
      std::uint64_t x = 1, h = 0;
      for (std::uint32_t i = first; i < last; ++i) {
        x = spin(w.app, x);
        query_counts c;
        bool hit = false;
        x = rsa_query(w, i, x, c, hit);
        rayprobe::commit(query_kind::primary, hit, c);
        rec.append({u, i - first}, record{hit ? static_cast<std::int32_t>(object_of(w, i)) : no_id,
                                          detail::query_fp(i)});
        h += hit;
      }
      hits += h;
      xs += x;
    });
    inv[issued_counter(query_kind::primary)] = w.queries;
    inv[hit_counter(query_kind::primary)] = hits;
    replayed = hits;
    sink += xs;
    sink += replay(w, rec, {}, true).sink;  // the checked replay
    return inv;
  };
  const bool cpu_clock = cpu;
  e.timed_run = [&] {
    std::atomic<std::uint64_t> xs{0};
    stopwatch<steady_clock> s;
    const double cpu_sum = over_units(w, [&](unsigned, std::uint32_t first, std::uint32_t last) {
      std::uint64_t x = 1;
      for (std::uint32_t i = first; i < last; ++i) {
        x = spin(w.app, x);
        no_counts c;
        bool hit = false;
        x = rsa_query(w, i, x, c, hit);
      }
      xs += x;
    });
    const double wall = s.seconds();
    out.costs.TR.push_back(cpu_sum);
    sink += xs;
    return timed_times{cpu_clock ? cpu_sum : wall, -1, wall};
  };
  counts inv;
  e.replay_run = [&] {
    replay_times t;
    const replay_run bare = replay(w, rec, {});
    const replay_run est = replay(w, rec, timing, false, fenced, batch_cpu);
    t.TR_MIN = cpu ? bare.cpu_seconds : bare.seconds;
    t.TMIN_RSA = !difference ? est.tmin
                 : cpu       ? bare.cpu_seconds - est.cpu_seconds
                             : bare.seconds - est.seconds;
    out.costs.bare.push_back(bare.cpu_seconds);
    out.costs.extra.push_back(difference ? est.cpu_seconds : est.cpu_seconds - bare.cpu_seconds);
    sink += bare.sink + est.sink;
    t.invariants[issued_counter(query_kind::primary)] = w.queries;
    t.invariants[hit_counter(query_kind::primary)] = replayed;
    return t;
  };
  e.t_it_model = [&](const counts& c, double tmin) {
    if (replayed == 0 || tmin <= 0) return -1.0;
    if (c_fail < 0)
      c_fail = failing_test_seconds(w, c[counter::tests] - c[counter::successes], cpu || batch_cpu);
    const double m =
        static_cast<double>(c[counter::successes]) * (tmin / static_cast<double>(replayed)) +
        static_cast<double>(c[counter::tests] - c[counter::successes]) * c_fail;
    out.costs.T_IT.push_back(m);
    return m;
  };
  protocol_settings p;
  p.repeats = repeats;
  p.max_cv = max_cv;
  std::unique_ptr<competitor> busy;
  if (w.noise) busy = std::make_unique<competitor>();
  out.row = run_experiment(e, p);
  for (auto* v : {&out.costs.bare, &out.costs.extra, &out.costs.TR})  // the repeats' only
    v->erase(v->begin(), v->begin() + std::min<std::ptrdiff_t>(
                                          p.warmup, static_cast<std::ptrdiff_t>(v->size())));
  detail::sink = sink;
  return out;
}

}  // namespace rayprobe::study
