// The traversal-like loop of bench_hooks, included by a translation unit with the hooks on and by
// one with them off. Each query walks `depth` inner nodes doing a slab test per node, then a
// leaf with `leaf_prims` sphere-like tests; every node entry is a step, every primitive a test.
#pragma once
#include <rayprobe/probe/hooks.hpp>

#include <atomic>
#include <cstdint>
#include <vector>

namespace bench {

struct work {
  std::vector<float> boxes;  // 6 floats per inner node
  std::vector<float> prims;  // 4 floats per primitive
  int depth = 24;
  int leaf_prims = 4;
};

inline work make_work() {
  work w;
  std::uint32_t s = 1;
  auto rnd = [&] {
    s = s * 1664525u + 1013904223u;
    return static_cast<float>(s >> 8) / 16777216.0f;
  };
  for (int i = 0; i < 6 * 1024; ++i) w.boxes.push_back(rnd() * 2 - 1);
  for (int i = 0; i < 4 * 1024; ++i) w.prims.push_back(rnd() * 2 - 1);
  return w;
}

/// How a variant counts.
enum class mode { hooks, atomics };

inline std::atomic<std::uint64_t> shared_queries{0}, shared_steps{0}, shared_tests{0},
    shared_successes{0};

RAYPROBE_SWITCHED_BEGIN  // the body differs with the hooks on and off

    /// One query: returns a value so that nothing is optimised away.
    template <mode M>
    inline float query(const work& w, std::uint32_t q) {
  if constexpr (M == mode::hooks) RAYPROBE_QUERY_BEGIN(rayprobe::query_kind::primary);
  const float ox = static_cast<float>(q % 97) * 0.01f, oy = static_cast<float>(q % 89) * 0.01f;
  float acc = 0;
  std::uint32_t node = q & 1023u;
  for (int d = 0; d < w.depth; ++d) {
    if constexpr (M == mode::hooks)
      RAYPROBE_STEP_GENERIC();
    else
      shared_steps.fetch_add(1, std::memory_order_relaxed);
    const float* b = &w.boxes[6 * node];
    const float t0 = (b[0] - ox) * (b[3] + 2.0f), t1 = (b[1] - oy) * (b[4] + 2.0f);
    acc += t0 < t1 ? t0 : t1;
    node = (node * 2 + (t0 < t1 ? 1u : 2u)) & 1023u;
  }
  if constexpr (M == mode::hooks)
    RAYPROBE_STEP_LEAF(w.leaf_prims);
  else
    shared_steps.fetch_add(1, std::memory_order_relaxed);
  bool hit = false;
  for (int p = 0; p < w.leaf_prims; ++p) {
    const float* s = &w.prims[4 * ((node + static_cast<std::uint32_t>(p)) & 1023u)];
    const float dx = s[0] - ox, dy = s[1] - oy;
    const bool ok = dx * dx + dy * dy < s[3] * s[3];
    if constexpr (M == mode::hooks) {
      RAYPROBE_TEST(ok);
    } else {
      shared_tests.fetch_add(1, std::memory_order_relaxed);
      if (ok) shared_successes.fetch_add(1, std::memory_order_relaxed);
    }
    hit |= ok;
    acc += ok ? dx : dy;
  }
  if constexpr (M == mode::hooks)
    RAYPROBE_QUERY_END(hit);
  else
    shared_queries.fetch_add(1, std::memory_order_relaxed);
  return acc;
}

RAYPROBE_SWITCHED_END

}  // namespace bench
