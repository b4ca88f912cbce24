#pragma once
/// \file tp/counts.hpp
/// The invariants a testing procedure reports: per query kind, the queries issued and those that
/// hit (every correct RSA reproduces them exactly), and the total-internal-reflection events.

#include <array>
#include <cstdint>
#include <string>

#include "../probe/counters.hpp"

namespace rayprobe::tp {

/// Queries issued and hitting, per query kind, and TIR events.
struct ray_counts {
  std::array<std::uint64_t, query_kind_count> issued{};  ///< by query_kind
  std::array<std::uint64_t, query_kind_count> hits{};    ///< by query_kind
  std::uint64_t tir = 0;  ///< refraction rays not traced for total internal reflection

  /// Queries of kind k issued.
  std::uint64_t issued_of(query_kind k) const { return issued[static_cast<std::size_t>(k)]; }
  /// Queries of kind k that hit an object (for shadow rays: were occluded).
  std::uint64_t hits_of(query_kind k) const { return hits[static_cast<std::size_t>(k)]; }
  /// All queries issued.
  std::uint64_t total() const {
    std::uint64_t n = 0;
    for (std::uint64_t v : issued) n += v;
    return n;
  }
  /// Counts one query of kind k.
  void count(query_kind k, bool hit) {
    ++issued[static_cast<std::size_t>(k)];
    if (hit) ++hits[static_cast<std::size_t>(k)];
  }
  /// Adds another set of counts.
  ray_counts& operator+=(const ray_counts& o) {
    for (std::size_t i = 0; i < query_kind_count; ++i) {
      issued[i] += o.issued[i];
      hits[i] += o.hits[i];
    }
    tir += o.tir;
    return *this;
  }
  /// The invariants as core counts (issued and hit counters only), as the protocol takes them.
  rayprobe::counts invariants() const {
    rayprobe::counts c;
    for (query_kind k : all_query_kinds) {
      c[issued_counter(k)] = issued_of(k);
      c[hit_counter(k)] = hits_of(k);
    }
    return c;
  }
  friend bool operator==(const ray_counts& a, const ray_counts& b) {
    return a.issued == b.issued && a.hits == b.hits && a.tir == b.tir;
  }
  friend bool operator!=(const ray_counts& a, const ray_counts& b) { return !(a == b); }

  /// One line, e.g. "primary 263169/263169 shadow 954368/... tir 0" (issued/hit per kind used).
  std::string str() const {
    std::string s;
    for (query_kind k : all_query_kinds) {
      if (!issued_of(k)) continue;
      s += (s.empty() ? "" : " ") + std::string(name(k)) + " " + std::to_string(issued_of(k)) +
           "/" + std::to_string(hits_of(k));
    }
    return s + (s.empty() ? "" : " ") + "tir " + std::to_string(tir);
  }
};

}  // namespace rayprobe::tp
