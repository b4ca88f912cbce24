#pragma once
/// \file scene/gltf.hpp
/// read_gltf: a glTF 2.0 file (.gltf or .glb) as a scene of triangles, through tinygltf
/// (CMake target rayprobe::gltf).
///
/// What is loaded (geometry, materials, view, lights), what is refused and what is warned of:
/// docs/gltf.md.

#include <functional>
#include <iostream>
#include <string>

#include "../probe/error.hpp"
#include "detail/gltf_load.hpp"
#include "detail/gltf_material.hpp"
#include "detail/gltf_nodes.hpp"
#include "detail/gltf_view.hpp"
#include "scene.hpp"

namespace rayprobe::scene {

/// Receives one warning, formatted `[rayprobe.gltf] file: message`.
using gltf_warning_handler = std::function<void(const std::string& warning)>;

/// Reads a glTF 2.0 file (.gltf or .glb, told apart by the binary magic, else the extension)
/// as a scene of triangles, with its view, lights and materials (docs/gltf.md); warnings go
/// to `on_warning` (std::cerr when empty).
inline scene read_gltf(const std::string& path, const gltf_warning_handler& on_warning = {}) {
  location file_loc;
  file_loc.file = path;
  const std::function<void(const std::string&)> warn = [&](const std::string& message) {
    const std::string text = error("rayprobe.gltf", message, file_loc).what();
    if (on_warning)
      on_warning(text);
    else
      std::cerr << text << '\n';
  };
  const tinygltf::Model model = detail::gltf_load_model(path, warn);
  scene out;
  out.name = path;
  for (std::size_t i = 0; i < model.materials.size(); ++i) {
    const std::string& n = model.materials[i].name;
    out.materials.push_back(detail::gltf_convert_material(
        model.materials[i],
        "material " + (n.empty() ? std::string() : "'" + n + "' ") + "(" + std::to_string(i) + ")",
        path));
  }
  detail::gltf_walk walk(model, path, out, warn);
  walk.run(detail::gltf_roots(model, path, warn));
  detail::gltf_set_view(out, model, walk.camera(), walk.box(), warn);
  detail::gltf_add_lights(out, model, walk.lights(), walk.box(), path, warn);
  return out;
}

}  // namespace rayprobe::scene
