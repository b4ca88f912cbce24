#pragma once
/// \file rsa/registry.hpp
/// The reference RSAs by name: rsa::build("bvh:ct=1,ci=1,leaf=8", scene) builds one from its spec
/// (rsa/settings.hpp) and times the build; rsa::known() lists the names.
///
/// An RSA here has a constructor `(std::shared_ptr<const scene::prepared_scene>, const
/// settings&)` that reads its settings; build() then rejects any key it did not read. The grid and
/// the kd-tree are registered when their headers exist.

#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "../probe/error.hpp"
#include "../probe/timer.hpp"
#include "../scene/prepared.hpp"
#include "bvh.hpp"
#include "naive.hpp"
#include "settings.hpp"
#include "shooter.hpp"

#if __has_include("grid.hpp")
#include "grid.hpp"
#define RAYPROBE_RSA_HAVE_GRID 1
#else
#define RAYPROBE_RSA_HAVE_GRID 0
#endif
#if __has_include("kdtree.hpp")
#include "kdtree.hpp"
#define RAYPROBE_RSA_HAVE_KDTREE 1
#else
#define RAYPROBE_RSA_HAVE_KDTREE 0
#endif

namespace rayprobe::rsa {

namespace detail {
/// Constructs RSA over s; with the source scene for the RSAs that use it (the grid's exact
/// object-cell overlap, the kd-tree's perfect splits).
template <class RSA>
std::shared_ptr<const RSA> construct(const std::shared_ptr<const scene::prepared_scene>& s,
                                     const settings& set, const scene::scene* source) {
#if RAYPROBE_RSA_HAVE_GRID
  if constexpr (std::is_same_v<RSA, grid>)
    if (source) return std::make_shared<const RSA>(s, *source, set);
#endif
#if RAYPROBE_RSA_HAVE_KDTREE
  if constexpr (std::is_same_v<RSA, kdtree>)
    if (source) return std::make_shared<const RSA>(s, set, *source);
#endif
  (void)source;
  return std::make_shared<const RSA>(s, set);
}

/// Builds RSA over s with settings set, timing the constructor (steady clock, wall time).
template <class RSA>
built_rsa build_timed(const std::shared_ptr<const scene::prepared_scene>& s, const settings& set,
                      const scene::scene* source) {
  rayprobe::stopwatch<> w;
  auto rsa = construct<RSA>(s, set, source);
  const double seconds = w.seconds();
  set.check_unused();
  return make_built(std::move(rsa), seconds);
}
}  // namespace detail

/// The names of the RSAs build() knows, e.g. {"naive", "bvh", "grid", "kdtree"}.
inline std::vector<std::string> known() {
  std::vector<std::string> k{"naive", "bvh"};
#if RAYPROBE_RSA_HAVE_GRID
  k.push_back("grid");
#endif
#if RAYPROBE_RSA_HAVE_KDTREE
  k.push_back("kdtree");
#endif
  return k;
}

/// Builds the RSA named by `spec` (e.g. "naive", "bvh:leaf=4", "grid:rule=woo,D=1") over the
/// prepared scene, with its build time (wall clock) in build_seconds. parse_error for a malformed
/// spec or a bad setting, usage_error for an unknown name or no scene. `source`, the scene `s` was
/// prepared from, lets the grid use exact object-cell overlap and the kd-tree perfect splits;
/// without it they fall back to bounding boxes (and say so in their names).
inline built_rsa build(const std::string& spec, std::shared_ptr<const scene::prepared_scene> s,
                       const scene::scene* source = nullptr) {
  const settings set(spec);
  if (!s) RAYPROBE_THROW(usage_error("rayprobe.rsa", "'" + spec + "': no prepared scene given"));
  const std::string& n = set.name();
  if (n == "naive") return detail::build_timed<naive>(s, set, source);
  if (n == "bvh") return detail::build_timed<bvh>(s, set, source);
#if RAYPROBE_RSA_HAVE_GRID
  if (n == "grid") return detail::build_timed<grid>(s, set, source);
#endif
#if RAYPROBE_RSA_HAVE_KDTREE
  if (n == "kdtree") return detail::build_timed<kdtree>(s, set, source);
#endif
  std::string list;
  const auto k = known();
  for (const std::string& name : k) list += (list.empty() ? "" : ", ") + name;
  RAYPROBE_THROW(
      usage_error("rayprobe.rsa", "'" + spec + "': unknown RSA '" + n + "' (known: " + list + ")"));
}

}  // namespace rayprobe::rsa
