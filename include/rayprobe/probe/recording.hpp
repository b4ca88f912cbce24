#pragma once
/// \file probe/recording.hpp
/// The ideal RSA's array AS (docs/method.md §4): per query, the id of the object the recorded run
/// found (−1 for none) and a fingerprint of the query, keyed by a deterministic work unit and the
/// query's index within it; optionally a fixed-size payload per query (e.g. a black-box RSA's hit,
/// returned on replay so the application stays in lockstep). 8 bytes per query without payload.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "clock.hpp"
#include "error.hpp"
#include "hash.hpp"

namespace rayprobe {

/// A deterministic key of a query: the TP's work unit (e.g. a tile) and the query's index in it.
/// A purely sequential TP uses unit 0 and the query's number.
struct query_key {
  std::uint32_t unit = 0;
  std::uint32_t index = 0;
};

/// The id recorded for a query that found no object.
inline constexpr std::int32_t no_id = -1;

namespace detail {
/// The constants of a fingerprint's word n.
constexpr std::uint32_t fingerprint_key(std::uint32_t n) { return n * 0x9E3779B1u + 0x7F4A7C15u; }
constexpr std::uint32_t fingerprint_multiplier(std::uint32_t n) {
  return 0x85EBCA77u + n * 0x27D4EB2Eu;
}  // odd
struct fingerprint_constants8 {
  std::uint32_t k[8], m[8];
};
constexpr fingerprint_constants8 fingerprint_constants_from(std::uint32_t first) {
  fingerprint_constants8 c{};
  for (std::uint32_t i = 0; i < 8; ++i) {
    c.k[i] = fingerprint_key(first + i);
    c.m[i] = fingerprint_multiplier(first + i);
  }
  return c;
}
/// Those of words 0..7.
inline constexpr fingerprint_constants8 fingerprint_first8 = fingerprint_constants_from(0);
}  // namespace detail

/// A compact fingerprint of a query, from its ray (quantised to float) and, e.g., its ray-tree
/// depth: replay compares it to detect a run that no longer issues the recorded queries.
///
/// Numbers go in as floats (so the last bits of double noise do not matter; +0 and -0 alike),
/// best two at a time (one conversion for the pair). Word n (a float's bits, or an integer) adds
/// (w ^ k_n) * m_n to a 32-bit sum, with constants k_n and odd m_n of its position: each term is
/// a bijection of its word, so a change in any one word always changes the sum, and value() is a
/// bijective mix of the sum. The terms are independent (no chain of multiplies) and branch-free,
/// a few cycles per query.
class fingerprint {
 public:
  /// Adds a number, quantised to float.
  fingerprint& add(double v) { return add_bits(rayprobe::hash::float_bits(v)); }
  /// Adds two numbers, quantised to float: the same as add(a).add(b), in one conversion.
  fingerprint& add(double a, double b) {
    const std::uint64_t w = rayprobe::hash::float_pair_bits(a, b);
    add_bits(static_cast<std::uint32_t>(w));
    return add_bits(static_cast<std::uint32_t>(w >> 32));
  }
  /// Adds eight numbers, quantised to float: the same as add(v[0]) ... add(v[7]), as the first
  /// words in four conversions and four vector multiplies.
  fingerprint& add8(const double (&v)[8]) {
    if (n_ != 0) {
      for (double x : v) add(x);
      return *this;
    }
    h_ +=
        rayprobe::hash::float_terms8(v, detail::fingerprint_first8.k, detail::fingerprint_first8.m);
    n_ = 8;
    return *this;
  }
  /// Adds an integer (a depth, a kind).
  fingerprint& add_int(std::uint32_t v) { return add_bits(v ^ 0x9E3779B9u); }
  /// The 32-bit value.
  std::uint32_t value() const {
    std::uint32_t h = h_ ^ (n_ * 0x27D4EB2Fu);
    h ^= h >> 16;
    h *= 0x85EBCA6Bu;
    h ^= h >> 13;
    h *= 0xC2B2AE35u;
    h ^= h >> 16;
    return h;
  }

 private:
  fingerprint& add_bits(std::uint32_t bits) {
    h_ += (bits ^ detail::fingerprint_key(n_)) * detail::fingerprint_multiplier(n_);
    ++n_;
    return *this;
  }
  std::uint32_t h_ = 2166136261u;
  std::uint32_t n_ = 0;  ///< words added so far
};

/// One recorded query.
struct record {
  std::int32_t id;            ///< object id, or no_id
  std::uint32_t fingerprint;  ///< fingerprint of the query
};
static_assert(sizeof(record) == 8, "a record is 8 bytes");

namespace detail {
/// A copy of r made in a register: its two halves are read as they were written and joined, so
/// the 8-byte store does not wait on a load that two 4-byte stores just before cannot forward
/// (the record a caller has just built on its stack).
inline record repacked(const record& r) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  const std::uint64_t bits = static_cast<std::uint32_t>(r.id) | std::uint64_t{r.fingerprint} << 32;
  record out;
  std::memcpy(&out, &bits, sizeof out);
  return out;
#else
  return r;
#endif
}
}  // namespace detail

/// What a recording belongs to: a replay of another scene or TP is refused.
struct recording_info {
  std::string scene;                    ///< e.g. "balls:4"
  std::uint64_t scene_fingerprint = 0;  ///< a hash of the scene's data
  std::string tp;                       ///< the testing procedure with its settings
  std::uint32_t payload_bytes = 0;      ///< bytes of payload per query (0: none)
};

/// A recording in memory. Units are fixed at construction; a unit is written by one thread at a
/// time, in query order, so several threads can record different units at once.
class recording {
 public:
  recording(recording_info info, std::uint32_t units) : info_(std::move(info)), units_(units) {}

  const recording_info& info() const { return info_; }
  /// Number of work units.
  std::uint32_t units() const { return static_cast<std::uint32_t>(units_.size()); }
  /// Queries recorded in all units.
  std::uint64_t queries() const {
    std::uint64_t n = 0;
    for (const auto& u : units_) n += u.records.size();
    return n;
  }

  /// Appends the record of query k; k.index must be the unit's next index.
  void append(const query_key& k, const record& r, const void* payload = nullptr) {
    if (RAYPROBE_UNLIKELY(k.unit >= units_.size())) bad_unit(k);
    unit_data& u = units_[k.unit];
    if (RAYPROBE_UNLIKELY(k.index != u.records.size())) bad_index(k, u.records.size());
    u.records.push_back(detail::repacked(r));
    if (info_.payload_bytes) {
      const auto* p = static_cast<const unsigned char*>(payload);
      if (RAYPROBE_UNLIKELY(!p)) no_payload();
      u.payload.insert(u.payload.end(), p, p + info_.payload_bytes);
    }
  }

  /// The records of one unit.
  const std::vector<record>& unit(std::uint32_t u) const { return units_.at(u).records; }
  /// A 64-bit hash of every unit's records (size, then ids and fingerprints) in unit order: two
  /// recordings of one scene and TP with equal digests name the same object for every query, so
  /// their replays make the same tests (barring a 2^-64 collision). Payloads are left out.
  std::uint64_t digest() const {
    std::uint64_t h = rayprobe::hash::fnv1a64(nullptr, 0);
    for (const auto& u : units_) {
      const std::uint64_t n = u.records.size();
      h = rayprobe::hash::fnv1a64(&n, sizeof n, h);
      h = rayprobe::hash::fnv1a64(u.records.data(), n * sizeof(record),
                                  h);  // id, fingerprint: 8 bytes each
    }
    return h;
  }
  /// The payloads of one unit (payload_bytes per record).
  const std::vector<unsigned char>& unit_payload(std::uint32_t u) const {
    return units_.at(u).payload;
  }
  /// Replaces a unit's records (used by the file reader).
  void set_unit(std::uint32_t u, std::vector<record> r, std::vector<unsigned char> payload) {
    units_.at(u).records = std::move(r);
    units_.at(u).payload = std::move(payload);
  }

 private:
  struct alignas(64) unit_data {  // a cache line of its own: units are recorded by several threads
    std::vector<record> records;
    std::vector<unsigned char> payload;
  };
  // The errors of append, out of its way.
  [[noreturn]] RAYPROBE_COLD void bad_unit(const query_key& k) const {
    RAYPROBE_THROW(usage_error("rayprobe.record", "unit " + std::to_string(k.unit) +
                                                      " out of range: the recording has " +
                                                      std::to_string(units_.size()) + " units"));
  }
  [[noreturn]] RAYPROBE_COLD static void bad_index(const query_key& k, std::size_t next) {
    RAYPROBE_THROW(usage_error("rayprobe.record", "unit " + std::to_string(k.unit) +
                                                      ": query index " + std::to_string(k.index) +
                                                      " recorded out of order (next is " +
                                                      std::to_string(next) + ")"));
  }
  [[noreturn]] RAYPROBE_COLD static void no_payload() {
    RAYPROBE_THROW(usage_error("rayprobe.record", "this recording needs a payload per query"));
  }
  recording_info info_;
  std::vector<unit_data> units_;
};

/// Whether a replay stops at the first mismatch (strict) or counts mismatches and goes on with
/// the recorded answers (checking; such a run is never timed).
enum class replay_mode { strict, checking };

/// Recorded units read on demand, e.g. from a recording file (recording_file.hpp), so a replay
/// needs memory for the units being replayed only.
class unit_source {
 public:
  virtual ~unit_source() = default;
  /// What the recording belongs to.
  virtual const recording_info& info() const = 0;
  /// Number of work units.
  virtual std::uint32_t units() const = 0;
  /// Queries recorded in unit u (without reading its records).
  virtual std::uint32_t unit_size(std::uint32_t u) = 0;
  /// Reads and checks unit u's records and payloads.
  virtual void load_unit(std::uint32_t u, std::vector<record>& records,
                         std::vector<unsigned char>& payload) = 0;
};

/// Reads a recording back in query order, checking each query's fingerprint. Each unit is read by
/// one thread at a time; different units may be replayed by different threads at once.
///
/// From a unit_source, a unit is read when its first query is asked, and freed when the thread
/// that finished it starts another unit, so memory holds about one unit per replaying thread.
/// The seconds spent reading (load_seconds()) are the caller's to keep out of its times.
class replayer {
 public:
  explicit replayer(const recording& r, replay_mode mode = replay_mode::strict)
      : info_(r.info()), mode_(mode), view_(r.units()) {
    for (std::uint32_t u = 0; u < r.units(); ++u) {
      view_[u].records = r.unit(u).data();
      view_[u].size = static_cast<std::uint32_t>(r.unit(u).size());
      view_[u].ready = view_[u].size;
      view_[u].payload = r.unit_payload(u).data();
    }
  }
  /// Streams the units from `source`, which must outlive the replayer.
  explicit replayer(unit_source& source, replay_mode mode = replay_mode::strict)
      : info_(source.info()),
        mode_(mode),
        source_(&source),
        view_(source.units()),
        loaded_(source.units()) {}

  /// The recorded id of query k, after checking that the query is the recorded one.
  std::int32_t next(const query_key& k, std::uint32_t fp) {
    const record& r = at(k);
    if (RAYPROBE_UNLIKELY(r.fingerprint != fp)) mismatch(k, r.fingerprint, fp);
    return r.id;
  }
  /// The recorded id of query k without the fingerprint check (for timed replays after a
  /// checked one: the order of units and indices is still checked).
  std::int32_t next_unchecked(const query_key& k) { return at(k).id; }
  /// The recorded payload of query k (payload_bytes of it), or nullptr without payload; valid
  /// for a query the calling thread has just been given by next().
  const unsigned char* payload(const query_key& k) const {
    if (!info_.payload_bytes) return nullptr;
    return view_[k.unit].payload + static_cast<std::size_t>(k.index) * info_.payload_bytes;
  }
  /// Checks that every recorded query was replayed; throws divergence_error naming the first unit
  /// that was not replayed completely.
  void finish() const {
    for (std::uint32_t u = 0; u < units(); ++u) {
      const std::uint32_t n = unit_size(u);
      if (view_[u].next != n)
        RAYPROBE_THROW(
            divergence_error("rayprobe.replay", "unit " + std::to_string(u) + ": " +
                                                    std::to_string(n) + " queries recorded, " +
                                                    std::to_string(view_[u].next) + " replayed"));
    }
  }
  /// Mismatches seen (checking mode).
  std::uint64_t mismatches() const { return mismatches_.load(); }
  /// Queries replayed so far in unit u.
  std::uint32_t replayed(std::uint32_t u) const { return view_.at(u).next; }
  /// Seconds spent reading units from the source (0 for a recording in memory).
  double load_seconds() const {
    std::lock_guard<std::mutex> lock(load_mutex_);
    return load_seconds_;
  }
  /// The same reads in the reading threads' CPU time, summed over the threads (what a run timed in
  /// CPU time spent on them).
  double load_cpu_seconds() const {
    std::lock_guard<std::mutex> lock(load_mutex_);
    return static_cast<double>(load_cpu_ticks_) * thread_cpu_clock::seconds_per_tick();
  }
  /// Units read from the source so far, and the most held in memory at once.
  std::uint32_t units_loaded() const {
    std::lock_guard<std::mutex> lock(load_mutex_);
    return loads_;
  }
  std::uint32_t most_units_held() const {
    std::lock_guard<std::mutex> lock(load_mutex_);
    return most_held_;
  }

 private:
  // One cache line a unit: two threads replaying neighbouring units would otherwise share the
  // line each query writes (`next`), and its traffic between their cores lengthened TR_MIN on two
  // threads (the synthetic workload's bare replay: 9.5 ms of CPU time on one thread, up to 14 on
  // two).
  struct alignas(64) unit_view {
    const record* records = nullptr;
    const unsigned char* payload = nullptr;
    std::uint32_t size = 0;
    std::uint32_t next = 0;   ///< the next query index to replay
    std::uint32_t ready = 0;  ///< size while the records are in memory, else 0
  };
  struct unit_buffer {
    std::vector<record> records;
    std::vector<unsigned char> payload;
    std::thread::id owner;
    bool held = false;
  };

  std::uint32_t units() const { return static_cast<std::uint32_t>(view_.size()); }
  std::uint32_t unit_size(std::uint32_t u) const {
    if (view_[u].records || !source_) return view_[u].size;
    std::lock_guard<std::mutex> lock(load_mutex_);
    return source_->unit_size(u);
  }

  // The record of query k: one bounds test of the unit and one of the index (the unit's next,
  // inside the unit) on the way of every query; loading and errors out of line.
  const record& at(const query_key& k) {
    if (RAYPROBE_UNLIKELY(k.unit >= view_.size())) out_of_order(k);
    unit_view& v = view_[k.unit];
    if (RAYPROBE_UNLIKELY(k.index != v.next || k.index >= v.ready)) return at_slow(k);
    v.next = k.index + 1;
    return v.records[k.index];
  }
  RAYPROBE_COLD const record& at_slow(const query_key& k) {
    unit_view& v = view_[k.unit];
    if (!v.records && source_) load(k.unit);
    if (k.index >= v.size || k.index != v.next) out_of_order(k);
    v.next = k.index + 1;
    return v.records[k.index];
  }
  void load(std::uint32_t u) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::uint64_t c0 = thread_cpu_clock::now();
    std::lock_guard<std::mutex> lock(load_mutex_);
    const std::thread::id me = std::this_thread::get_id();
    std::uint32_t held = 0;
    for (std::uint32_t i = 0; i < units(); ++i) {  // free the units this thread has finished
      unit_buffer& b = loaded_[i];
      if (b.held && b.owner == me && view_[i].next == view_[i].size) {
        view_[i].records = nullptr;  // its size and progress stay
        view_[i].payload = nullptr;
        view_[i].ready = 0;
        std::vector<record>().swap(b.records);
        std::vector<unsigned char>().swap(b.payload);
        b.held = false;
      }
      held += b.held;
    }
    unit_buffer& b = loaded_[u];
    source_->load_unit(u, b.records, b.payload);
    if (info_.payload_bytes && b.payload.size() != b.records.size() * info_.payload_bytes)
      RAYPROBE_THROW(format_error(
          "rayprobe.replay", "unit " + std::to_string(u) + ": " + std::to_string(b.payload.size()) +
                                 " payload bytes for " + std::to_string(b.records.size()) +
                                 " queries"));
    b.owner = me;
    b.held = true;
    ++loads_;
    most_held_ = std::max(most_held_, held + 1);
    view_[u].records = b.records.data();
    view_[u].payload = b.payload.data();
    view_[u].size = static_cast<std::uint32_t>(b.records.size());
    view_[u].ready = view_[u].size;
    load_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    load_cpu_ticks_ += thread_cpu_clock::now() - c0;
  }
  [[noreturn]] RAYPROBE_COLD void out_of_order(const query_key& k) const {
    std::string what;
    if (k.unit >= units())
      what = "unit " + std::to_string(k.unit) + " was not recorded (the recording has " +
             std::to_string(units()) + " units)";
    else if (k.index >= view_[k.unit].size)
      what = "unit " + std::to_string(k.unit) + ": query " + std::to_string(k.index) +
             " asked, but only " + std::to_string(view_[k.unit].size) + " were recorded";
    else
      what = "unit " + std::to_string(k.unit) + ": query " + std::to_string(k.index) +
             " asked out of order (next is " + std::to_string(view_[k.unit].next) + ")";
    RAYPROBE_THROW(
        divergence_error("rayprobe.replay", what + ": the run does not match the recording"));
  }
  RAYPROBE_COLD void mismatch(const query_key& k, std::uint32_t want, std::uint32_t got) {
    ++mismatches_;
    if (mode_ == replay_mode::checking) return;
    char buf[160];
    std::snprintf(buf, sizeof buf, "unit %u, query %u: recorded fingerprint %08x, replayed %08x",
                  k.unit, k.index, want, got);
    RAYPROBE_THROW(divergence_error("rayprobe.replay",
                                    std::string(buf) +
                                        ": the query differs from the recorded one (another scene, "
                                        "another testing procedure, or a non-deterministic one)"));
  }

  recording_info info_;
  replay_mode mode_;
  unit_source* source_ = nullptr;
  std::vector<unit_view> view_;
  std::vector<unit_buffer> loaded_;
  mutable std::mutex load_mutex_;
  double load_seconds_ = 0;
  std::uint64_t load_cpu_ticks_ = 0;
  std::uint32_t loads_ = 0, most_held_ = 0;
  std::atomic<std::uint64_t> mismatches_{0};
};

}  // namespace rayprobe
