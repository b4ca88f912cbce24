#pragma once
/// \file embree/embree.hpp
/// The Embree adapter's entry point: build(spec, scene, prepared) makes one of the three modes —
///   "embree"      native: Embree's BVH, traversal and float tests (black box)
///   "embree-user" user geometry: Embree's BVH and traversal over our exact, counted tests
///   "embree-bvh"  Embree's builder: a BVH we own, our instrumented traversal and tests
/// — as a counted and a timed shooter with its build time, and says which figures of the
/// minimum test output the mode can observe, with the reason for each one it cannot.

#include <memory>
#include <optional>
#include <string>

#include <rayprobe/method/minimum_test_output.hpp>
#include <rayprobe/probe/census.hpp>
#include <rayprobe/probe/error.hpp>
#include <rayprobe/probe/timer.hpp>
#include <rayprobe/rsa/settings.hpp>
#include <rayprobe/rsa/shooter.hpp>
#include <rayprobe/scene/prepared.hpp>
#include <rayprobe/scene/scene.hpp>

#include "builder.hpp"
#include "device.hpp"
#include "native.hpp"
#include "user_geometry.hpp"

namespace rayprobe::embree {

/// Why Embree's own data structure (NG, NE, NEE, NER) cannot be counted.
inline const char* census_reason =
    "Embree's BVH is internal to the library: its nodes cannot be counted";
/// Why Embree's traversal steps (N̄TS, N̄ETS, N̄EETS) cannot be counted.
inline const char* steps_reason =
    "Embree's traversal is internal to the library: its node visits cannot be counted";
/// Why native Embree's intersection tests (rITM, YRAT) cannot be counted.
inline const char* tests_reason =
    "Embree's triangle and sphere tests are internal to the library: they cannot be counted";

/// A built Embree mode: the shooters and build time as for a reference RSA, and what it can show.
struct built {
  rsa::built_rsa rsa;  ///< name, counted and timed shooters, build seconds (census: see below)
  std::optional<rayprobe::census> census;  ///< S subset, when observable
  std::string census_reason;               ///< why not, otherwise
  bool tests_observable = false;           ///< rITM and YRAT
  std::string tests_reason;
  bool steps_observable = false;  ///< N̄TS, N̄ETS, N̄EETS
  std::string steps_reason;

  /// Fills the fields of `o` this mode decides: rsa name, census and the observability flags.
  void describe(observations& o) const {
    o.rsa = rsa.name;
    o.census = census;
    if (!census) o.census_reason = census_reason;
    o.tests_observable = tests_observable;
    if (!tests_observable) o.tests_reason = tests_reason;
    o.steps_observable = steps_observable;
    if (!steps_observable) o.steps_reason = steps_reason;
  }
};

/// The mode names build() knows.
inline std::vector<std::string> modes() { return {"embree", "embree-user", "embree-bvh"}; }

/// Builds the mode named by `spec` (e.g. "embree", "embree-user:quality=medium",
/// "embree-bvh:leaf=4") over the scene and its prepared form, on a new Embree device made with
/// `device_config` (Embree's configuration string; "" for its defaults: all hardware threads for
/// the build). The build time is wall time around construction. parse_error for a bad setting,
/// usage_error for an unknown mode, rayprobe::error("rayprobe.embree") for what Embree rejects.
inline built build(const std::string& spec, const scene::scene& s,
                   std::shared_ptr<const scene::prepared_scene> p,
                   const std::string& device_config = "") {
  const rsa::settings set(spec);
  if (!p) RAYPROBE_THROW(usage_error("rayprobe.embree", "'" + spec + "': no prepared scene given"));
  built b;
  rayprobe::stopwatch<> w;
  if (set.name() == "embree") {
    auto m = std::make_shared<const native>(s, p, set, device_config);
    b.rsa = rsa::make_built(std::move(m), w.seconds());
    b.census_reason = census_reason;
    b.tests_reason = tests_reason;
    b.steps_reason = steps_reason;
  } else if (set.name() == "embree-user") {
    auto m = std::make_shared<const user_geometry>(p, set, device_config);
    b.rsa = rsa::make_built(std::move(m), w.seconds());
    b.census_reason = census_reason;
    b.tests_observable = true;
    b.steps_reason = steps_reason;
  } else if (set.name() == "embree-bvh") {
    auto m = std::make_shared<const builder_bvh>(p, set, device_config);
    b.rsa = rsa::make_built(std::move(m), w.seconds());
    b.census = b.rsa.census;
    b.tests_observable = true;
    b.steps_observable = true;
  } else {
    RAYPROBE_THROW(
        usage_error("rayprobe.embree", "unknown Embree mode '" + set.name() +
                                           "'; valid modes are embree, embree-user, embree-bvh"));
  }
  return b;
}

}  // namespace rayprobe::embree
