#pragma once
/// \file tp/random_rays.hpp
/// A testing procedure of seeded random rays: origins uniform in the scene's bounding box,
/// directions uniform on the unit sphere, one closest-hit query of kind `other` each, keyed in
/// units of 4096 rays.
///
/// Ray i is drawn from its own generator, seeded from (seed, i) by SplitMix64, so the rays do not
/// depend on the thread count, and the numbers come from integer arithmetic and <cmath> only (no
/// std:: distributions, whose output differs between standard libraries).

#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "../probe/error.hpp"
#include "../rsa/shooter.hpp"
#include "../scene/aabb.hpp"
#include "../scene/scene.hpp"
#include "counts.hpp"
#include "progress.hpp"
#include "work_units.hpp"

namespace rayprobe::tp {

/// Settings of the random-ray procedure.
struct random_settings {
  std::uint64_t count = 100000;  ///< rays
  std::uint64_t seed = 1;        ///< generator seed
  unsigned threads = 1;          ///< worker threads; 0: the hardware's count
  progress_fn progress;          ///< told of each finished unit
};

/// Rays per work unit.
inline constexpr std::uint32_t random_unit_rays = 4096;

/// What a random-ray run gives.
struct random_result {
  ray_counts counts;        ///< `other` queries issued and hitting
  std::string settings;     ///< e.g. "random:n=100000,seed=1"
  std::uint32_t units = 0;  ///< work units of random_unit_rays rays (the last one may be short)
  double seconds = 0;       ///< wall time of the run
};

namespace detail {
/// SplitMix64: the next value of state.
inline std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
/// A double uniform in [0, 1) from the top 53 bits.
inline double unit_double(std::uint64_t& state) {
  return static_cast<double>(splitmix64(state) >> 11) * (1.0 / 9007199254740992.0);
}
}  // namespace detail

/// Random ray number i of a run with this seed inside box b.
inline scene::ray random_ray(const scene::aabb& b, std::uint64_t seed, std::uint64_t i) {
  std::uint64_t mix = seed;
  std::uint64_t state = detail::splitmix64(mix) ^ (i * 0xD1B54A32D192ED03ull);
  scene::ray r;
  for (int k = 0; k < 3; ++k) {
    const double u = detail::unit_double(state);
    r.origin[k] = b.lo[k] + u * (b.hi[k] - b.lo[k]);
  }
  const double z = 2.0 * detail::unit_double(state) - 1.0;
  const double phi = 2.0 * 3.14159265358979323846 * detail::unit_double(state);
  const double s = std::sqrt(std::fmax(0.0, 1.0 - z * z));
  r.dir = scene::vec3(s * std::cos(phi), s * std::sin(phi), z);
  r.tmin = 0;
  r.tmax = scene::infinity;
  return r;
}

/// Shoots st.count random rays in scene s's bounding box through `shooter`.
inline random_result trace_random(const scene::scene& s, const rsa::shooter& shooter,
                                  const random_settings& st = {}) {
  const scene::aabb box = scene::bounds(s);
  if (box.empty() && st.count)
    RAYPROBE_THROW(rayprobe::usage_error("rayprobe.tp", "random: the scene has no bounding box"));
  const std::uint64_t units64 = (st.count + random_unit_rays - 1) / random_unit_rays;
  if (units64 > 0xFFFFFFFFull)
    RAYPROBE_THROW(rayprobe::usage_error("rayprobe.tp", "random: too many rays"));
  const auto start = std::chrono::steady_clock::now();
  std::vector<ray_counts> per_unit(static_cast<std::size_t>(units64));
  run_units(
      per_unit.size(), st.threads, st.progress, [&](std::size_t u, const std::atomic<bool>& stop) {
        const std::uint64_t first = std::uint64_t(u) * random_unit_rays;
        const std::uint64_t end = std::min(st.count, first + random_unit_rays);
        for (std::uint64_t i = first; i < end; ++i) {
          if (stop.load(std::memory_order_relaxed)) return;
          const query_key key{static_cast<std::uint32_t>(u), static_cast<std::uint32_t>(i - first)};
          const rsa::closest_hit h =
              shooter.closest(random_ray(box, st.seed, i), query_kind::other, key);
          per_unit[u].count(query_kind::other, h.found());
        }
      });
  random_result out;
  for (const ray_counts& c : per_unit) out.counts += c;
  out.units = static_cast<std::uint32_t>(units64);
  out.settings = "random:n=" + std::to_string(st.count) + ",seed=" + std::to_string(st.seed);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace rayprobe::tp
