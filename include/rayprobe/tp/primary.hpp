#pragma once
/// \file tp/primary.hpp
/// The simplest testing procedure: the SPD camera's primary rays only (one closest-hit query of
/// kind primary per pixel corner, no shading), in the SPD tracer's tiles and keys.

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "../probe/error.hpp"
#include "../rsa/shooter.hpp"
#include "../scene/scene.hpp"
#include "camera.hpp"
#include "counts.hpp"
#include "detail/tiles.hpp"
#include "progress.hpp"
#include "work_units.hpp"

namespace rayprobe::tp {

/// Settings of the primary-ray procedure.
struct primary_settings {
  int resolution = 0;    ///< pixels across and down; 0: the scene's view width
  unsigned threads = 1;  ///< worker threads; 0: the hardware's count
  int tile = 16;         ///< corner rays per tile side (the work unit)
  progress_fn progress;  ///< told of each finished tile
};

/// What a primary-ray run gives.
struct primary_result {
  ray_counts counts;               ///< primary queries issued and hitting
  std::vector<std::uint32_t> ids;  ///< per corner ray in raster order: the object hit, or no_object
  std::string settings;            ///< e.g. "primary:res=512"
  std::uint32_t units = 0;         ///< work units (tiles)
  double seconds = 0;              ///< wall time of the run
};

/// Shoots the primary rays of scene s's view through `shooter`. usage_error for bad settings.
inline primary_result trace_primary(const scene::scene& s, const rsa::shooter& shooter,
                                    const primary_settings& st = {}) {
  if (st.tile < 1 || st.tile > 4096)
    RAYPROBE_THROW(rayprobe::usage_error(
        "rayprobe.tp", "primary: tile " + std::to_string(st.tile) + " is outside 1..4096"));
  const int res = st.resolution ? st.resolution : s.camera.width;
  const corner_camera cam(s.camera, res, res);
  const auto start = std::chrono::steady_clock::now();
  const detail::tiling tiles{cam.columns(), cam.rows(), st.tile};
  std::vector<ray_counts> per_tile(tiles.count());
  primary_result out;
  out.ids.assign(static_cast<std::size_t>(cam.columns()) * cam.rows(), rsa::no_object);
  run_units(
      tiles.count(), st.threads, st.progress, [&](std::size_t t, const std::atomic<bool>& stop) {
        int c0, r0, c1, r1;
        tiles.bounds(t, c0, r0, c1, r1);
        std::uint32_t index = 0;
        for (int r = r0; r < r1; ++r)
          for (int c = c0; c < c1; ++c) {
            if (stop.load(std::memory_order_relaxed)) return;
            const query_key key{static_cast<std::uint32_t>(t), index++};
            const rsa::closest_hit h = shooter.closest(cam.ray(c, r), query_kind::primary, key);
            per_tile[t].count(query_kind::primary, h.found());
            out.ids[static_cast<std::size_t>(r) * cam.columns() + c] = h.id;
          }
      });
  for (const ray_counts& c : per_tile) out.counts += c;
  out.units = static_cast<std::uint32_t>(tiles.count());
  out.settings = "primary:res=" + std::to_string(res);
  if (st.tile != 16) out.settings += ",tile=" + std::to_string(st.tile);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace rayprobe::tp
