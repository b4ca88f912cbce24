#pragma once
/// \file tp/spd_tracer.hpp
/// The SPD testing procedure (docs/method.md §6): Whitted ray tracing of a scene at 512 × 512
/// pixels through the pixel corners, ray tree depth 5, shadow rays towards every light the surface
/// faces, reflection and refraction rays by the SPD's rules; the image averages the four corner
/// rays of each pixel.
///
/// Work units are tiles of tile × tile corner rays in raster order; each tile is traced by one
/// thread and issues its queries with keys {tile, index} in the same order on every run, so the
/// counts and the recording do not depend on the thread count.
///
/// Which surfaces are two-sided: transmitters (T > 0), and, for the teapot, the SPD Readme's one
/// exception, polygonal patches — the teapot is the only SPD scene whose patches are seen from
/// behind (its lid does not fit). The scene model has no per-object flag, so the rule is "patches
/// are two-sided" (spd_settings::two_sided_patches, on by default). It changes nothing for opaque
/// closed surfaces and only the sombrero's counts besides the teapot's.

#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "../probe/clock.hpp"
#include "../probe/error.hpp"
#include "../rsa/shooter.hpp"
#include "../scene/aabb.hpp"
#include "../scene/scene.hpp"
#include "camera.hpp"
#include "counts.hpp"
#include "detail/tiles.hpp"
#include "detail/whitted.hpp"
#include "image.hpp"
#include "progress.hpp"
#include "work_units.hpp"
#include "../method/number.hpp"

namespace rayprobe::tp {

/// Settings of the SPD testing procedure.
struct spd_settings {
  int resolution = 0;             ///< pixels across and down; 0: the scene's view (512 in the SPD)
  int max_depth = 5;              ///< ray tree depth, the primary ray is depth 1
  double offset = 1e-6;           ///< ray origin offset, as a fraction of the scene box diagonal
  bool two_sided_patches = true;  ///< treat polygonal patches as two-sided (the teapot rule)
  unsigned threads = 1;           ///< worker threads; 0: the hardware's count
  int tile = 16;                  ///< corner rays per tile side (the work unit)
  bool make_image = true;         ///< keep the corner colours and build the image
  progress_fn progress;  ///< told of each finished tile (e.g. terminal_progress("balls:4"))
};

/// What a run of the SPD testing procedure gives.
struct spd_result {
  ray_counts counts;        ///< queries issued and hitting per kind, and TIR events
  image picture;            ///< the rendered image (empty when make_image is off)
  std::string settings;     ///< the TP with its settings as recordings name it
  std::uint32_t units = 0;  ///< work units (tiles)
  double seconds = 0;       ///< wall time of the run (all rays, shading, image)
  /// The run's work: CPU time summed over every thread that did it (the calling thread's and the
  /// workers' own CPU clocks), the same for any thread count up to the machine's contention.
  double cpu_seconds = 0;
};

/// The settings string of recordings, e.g. "spd:res=512,depth=5" (plus the non-default choices).
inline std::string spd_settings_string(const spd_settings& st, int resolution) {
  std::string s =
      "spd:res=" + std::to_string(resolution) + ",depth=" + std::to_string(st.max_depth);
  if (st.offset != 1e-6) {
    s += ",offset=" + number::general(st.offset, 17);
  }
  if (!st.two_sided_patches) s += ",patches=one-sided";
  if (st.tile != 16) s += ",tile=" + std::to_string(st.tile);
  return s;
}

/// The resolution a run uses: the setting, else the scene's view width (its height must agree:
/// the SPD procedure renders square images).
inline int spd_resolution(const scene::scene& s, const spd_settings& st) {
  if (st.resolution) return st.resolution;
  if (s.camera.width != s.camera.height)
    RAYPROBE_THROW(rayprobe::usage_error(
        "rayprobe.tp", "spd: the view is " + std::to_string(s.camera.width) + "x" +
                           std::to_string(s.camera.height) +
                           ", not square; give the resolution in the settings"));
  return s.camera.width;
}

/// The number of work units of a run over s (the recording's unit count).
inline std::uint32_t spd_units(const scene::scene& s, const spd_settings& st) {
  const int res = spd_resolution(s, st);
  detail::tiling t{res + 1, res + 1, st.tile};
  return static_cast<std::uint32_t>(t.count());
}

/// Runs the SPD testing procedure over scene s, asking every query of `shooter` (an RSA built
/// over the same scene, object ids = indices in s.objects). usage_error for bad settings or a
/// degenerate view; exceptions of the shooter reach the caller, the other threads stopping at
/// their next ray tree.
inline spd_result trace_spd(const scene::scene& s, const rsa::shooter& shooter,
                            const spd_settings& st = {}) {
  auto fail = [](const std::string& what) {
    RAYPROBE_THROW(rayprobe::usage_error("rayprobe.tp", "spd: " + what));
  };
  if (st.max_depth < 1 || st.max_depth > 64)
    fail("depth " + std::to_string(st.max_depth) + " is outside 1..64");
  if (!(st.offset >= 0 && st.offset < 1)) fail("offset must be in [0, 1)");
  if (st.tile < 1 || st.tile > 4096)
    fail("tile " + std::to_string(st.tile) + " is outside 1..4096");
  const int res = spd_resolution(s, st);
  const corner_camera cam(s.camera, res, res);
  for (const scene::object& o : s.objects)
    if (o.material >= s.materials.size()) fail("an object's material index is out of range");
  for (std::size_t i = 0; i < s.materials.size(); ++i) {
    const scene::material& m = s.materials[i];
    if (!std::isfinite(m.ks) || !std::isfinite(m.t) ||
        (m.t > 0 && !(m.ior > 0 && std::isfinite(m.ior))))
      fail("material " + std::to_string(i) +
           " has a non-finite Ks or T, or a transmitter's index "
           "of refraction is not a positive number");
  }
  for (const scene::light& l : s.lights)
    if (!std::isfinite(l.position.x) || !std::isfinite(l.position.y) ||
        !std::isfinite(l.position.z))
      fail("a light position is not finite");

  const auto start = std::chrono::steady_clock::now();
  const std::uint64_t cpu_start = thread_cpu_clock::now();
  detail::whitted_scene ws;
  ws.s = &s;
  ws.max_depth = st.max_depth;
  ws.offset = st.offset * scene::bounds(s).diagonal();
  const std::size_t n_lights = s.lights.size();
  ws.light_intensity = n_lights ? std::sqrt(double(n_lights)) / (2.0 * double(n_lights)) : 0.5;
  ws.two_sided.resize(s.objects.size());
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const scene::object& o = s.objects[i];
    ws.two_sided[i] = s.materials[o.material].t > 0 ||
                      (st.two_sided_patches && o.kind() == scene::shape_kind::patch);
  }

  const detail::tiling tiles{cam.columns(), cam.rows(), st.tile};
  std::vector<ray_counts> per_tile(tiles.count());
  std::vector<vec3> corners;
  if (st.make_image) corners.resize(static_cast<std::size_t>(cam.columns()) * cam.rows());
  const double worker_cpu = run_units(
      tiles.count(), st.threads, st.progress, [&](std::size_t t, const std::atomic<bool>& stop) {
        int c0, r0, c1, r1;
        tiles.bounds(t, c0, r0, c1, r1);
        // The tile's counts in this thread's own memory until the tile is done:
        // neighbouring tiles' counts share cache lines, and two threads writing
        // them on every query passed the lines between their cores.
        ray_counts counts;
        detail::whitted w(ws, shooter, static_cast<std::uint32_t>(t), counts);
        for (int r = r0; r < r1; ++r)
          for (int c = c0; c < c1; ++c) {
            if (stop.load(std::memory_order_relaxed)) return;
            const vec3 col = w.trace(cam.ray(c, r), query_kind::primary, 1);
            if (st.make_image) corners[static_cast<std::size_t>(r) * cam.columns() + c] = col;
          }
        per_tile[t] = counts;
      });

  spd_result out;
  for (const ray_counts& c : per_tile) out.counts += c;
  out.units = static_cast<std::uint32_t>(tiles.count());
  out.settings = spd_settings_string(st, res);
  if (st.make_image) {
    out.picture.width = res;
    out.picture.height = res;
    out.picture.rgb.resize(3 * static_cast<std::size_t>(res) * res);
    const std::size_t cols = static_cast<std::size_t>(cam.columns());
    for (int y = 0; y < res; ++y)
      for (int x = 0; x < res; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * cols + x;
        const vec3 v =
            0.25 * (corners[i] + corners[i + 1] + corners[i + cols] + corners[i + cols + 1]);
        float* px = out.picture.at(x, y);
        for (int k = 0; k < 3; ++k) px[k] = std::isfinite(v[k]) ? static_cast<float>(v[k]) : 0.0f;
      }
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.cpu_seconds = static_cast<double>(thread_cpu_clock::now() - cpu_start) *
                        thread_cpu_clock::seconds_per_tick() +
                    worker_cpu;
  return out;
}

}  // namespace rayprobe::tp
