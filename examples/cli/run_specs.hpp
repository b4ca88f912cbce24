#pragma once
/// \file examples/cli/run_specs.hpp
/// The lists `rayprobe run` takes: scenes (`tetra:6`, `balls` at its paper size, or an NFF/glTF
/// file) and RSA specs (`grid:rule=woo,D=1,kdtree:ci=1,ct=1,bvh` — a comma starts a new spec
/// unless the next item is a bare `key=value`, which continues the previous spec's settings).

#include <string>
#include <vector>

#include <rayprobe/scene/scene.hpp>
#include <rayprobe/scene/spd/spd.hpp>

namespace rayprobe::cli {

/// A scene to measure, as the user named it: an SPD scene with its size, or a file.
struct scene_spec {
  std::string text;  ///< as given, e.g. "tetra:6"
  bool is_file = false;
  scene::spd::sized_name spd;  ///< the SPD scene and size (not a file)
};

/// Splits a scene list; every SPD item is read by scene::spd::parse_sized_name (unknown names
/// and bad sizes are usage_errors).
std::vector<scene_spec> parse_scene_list(const std::string& list);
/// Generates or loads one scene (name set to e.g. "tetra:6" or the file name).
scene::scene load_scene_spec(const scene_spec& s);
/// Splits an RSA list into specs, joining bare key=value items to the spec before them.
std::vector<std::string> parse_rsa_list(const std::string& list);
/// The ten SPD scenes at their paper sizes, "balls:4,gears:4,...".
std::string paper_scene_list();

}  // namespace rayprobe::cli
