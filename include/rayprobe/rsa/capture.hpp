#pragma once
/// \file rsa/capture.hpp
/// A shooter that passes every query on to another and keeps it (ray, kind, key, closest or any
/// hit), so a testing procedure's queries can be replayed in a tight loop, e.g. by benchmarks.
/// Keeping is not thread-safe: capture from a run of one thread.

#include <cstdint>
#include <string>
#include <vector>

#include "shooter.hpp"

namespace rayprobe::rsa {

/// One captured query.
struct captured_query {
  ray r;
  query_kind kind;
  query_key key;
  bool any;  ///< any-hit (occluded) rather than closest-hit
};

/// Passes queries on to `inner` and appends each to `out`.
class capturing_shooter final : public shooter {
 public:
  capturing_shooter(const shooter& inner, std::vector<captured_query>& out)
      : inner_(inner), out_(out) {}
  closest_hit closest(const ray& r, query_kind k, const query_key& key) const override {
    out_.push_back({r, k, key, false});
    return inner_.closest(r, k, key);
  }
  std::uint32_t occluded(const ray& r, query_kind k, const query_key& key) const override {
    out_.push_back({r, k, key, true});
    return inner_.occluded(r, k, key);
  }
  std::string name() const override { return inner_.name(); }

 private:
  const shooter& inner_;
  std::vector<captured_query>& out_;
};

/// The id `rec` recorded for each captured query (no_id for none), in the order they were asked.
inline std::vector<std::int32_t> recorded_ids(const rayprobe::recording& rec,
                                              const std::vector<captured_query>& qs) {
  std::vector<std::int32_t> ids;
  ids.reserve(qs.size());
  for (const captured_query& q : qs) ids.push_back(rec.unit(q.key.unit)[q.key.index].id);
  return ids;
}

}  // namespace rayprobe::rsa
