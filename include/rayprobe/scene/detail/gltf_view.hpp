#pragma once
/// \file scene/detail/gltf_view.hpp
/// The glTF reader's view and lights: the camera met in the node tree (or a view framing the
/// scene), and KHR_lights_punctual lights as NFF point lights (or one light by the eye).

#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <tiny_gltf.h>
#include <glm/glm.hpp>
#include <glm/gtc/constants.hpp>

#include "../scene.hpp"
#include "gltf_accessor.hpp"
#include "gltf_nodes.hpp"

namespace rayprobe::scene::detail {

/// Sets `out.camera` from the perspective camera `camera` (index, world transform), or frames
/// `box` when there is none or it cannot be used.
inline void gltf_set_view(scene& out, const tinygltf::Model& model,
                          const std::optional<std::pair<int, glm::dmat4>>& camera,
                          const gltf_box& box,
                          const std::function<void(const std::string&)>& warn) {
  const vec3 center = box.center();
  const double radius = box.radius();
  bool have_view = false;
  if (camera) {
    const tinygltf::PerspectiveCamera& pc =
        model.cameras[static_cast<std::size_t>(camera->first)].perspective;
    const glm::dmat4& w = camera->second;
    const vec3 from = vec3(w[3]);
    const vec3 dir = glm::dmat3(w) * vec3(0, 0, -1);
    const vec3 up = glm::dmat3(w) * vec3(0, 1, 0);
    const bool ok = std::isfinite(pc.yfov) && pc.yfov > 0.0 && pc.yfov < glm::pi<double>() &&
                    glm::length(dir) > 0.0 && glm::length(up) > 0.0 &&
                    glm::length(glm::cross(dir, up)) > 0.0;
    if (!ok) {
      warn("camera " + std::to_string(camera->first) +
           " has an unusable yfov or transform; framing the scene instead");
    } else {
      view& v = out.camera;
      const double h = static_cast<double>(v.height);
      v.from = from;
      const double dist = box.empty() ? 1.0 : glm::length(center - from);
      v.at = from + glm::normalize(dir) * (dist > 0.0 ? dist : 1.0);
      v.up = glm::normalize(up);
      v.angle = glm::degrees(2.0 * std::atan(std::tan(pc.yfov / 2.0) * (h - 1.0) / h));
      if (std::isfinite(pc.znear) && pc.znear > 0.0) v.hither = pc.znear;
      if (pc.aspectRatio > 0.0 && std::abs(pc.aspectRatio - 1.0) > 1e-6)
        warn("camera " + std::to_string(camera->first) + ": aspect ratio " +
             std::to_string(pc.aspectRatio) + " ignored (the view is square)");
      have_view = true;
    }
  }
  if (!have_view) {
    view& v = out.camera;
    v.angle = 45.0;
    v.at = center;
    v.up = vec3(0, 1, 0);
    v.from = center + glm::normalize(vec3(1, 1, 1)) * (radius / std::sin(glm::radians(22.5)));
  }
}

/// Appends the lights met in the node tree (index, world transform) to `out.lights`, or one
/// white light above the eye when there are none.
inline void gltf_add_lights(scene& out, const tinygltf::Model& model,
                            const std::vector<std::pair<int, glm::dmat4>>& lights,
                            const gltf_box& box, const std::string& path,
                            const std::function<void(const std::string&)>& warn) {
  const vec3 center = box.center();
  const double radius = box.radius();
  for (const auto& [index, w] : lights) {
    const tinygltf::Light& l = model.lights[static_cast<std::size_t>(index)];
    light out_light;
    out_light.has_color = true;
    if (l.color.size() >= 3) out_light.color = vec3(l.color[0], l.color[1], l.color[2]);
    if (l.type == "directional") {
      const vec3 d = glm::dmat3(w) * vec3(0, 0, -1);
      if (!(glm::length(d) > 0.0)) {
        warn("directional light " + std::to_string(index) + " has no direction; skipped");
        continue;
      }
      out_light.position = center - glm::normalize(d) * (100.0 * radius);
      warn("directional light " + std::to_string(index) +
           " placed as a point light 100 scene radii away");
    } else {
      if (l.type == "spot")
        warn("spot light " + std::to_string(index) + " loaded as a point light");
      else if (l.type != "point")
        warn("light " + std::to_string(index) + " of unknown type '" + l.type +
             "' loaded as a point light");
      out_light.position = vec3(w[3]);
    }
    if (!std::isfinite(out_light.color.x) || !std::isfinite(out_light.color.y) ||
        !std::isfinite(out_light.color.z))
      gltf_fail(path, "light " + std::to_string(index) + ": colour is not finite");
    out.lights.push_back(out_light);
  }
  if (out.lights.empty()) {
    light l;
    l.position = out.camera.from + glm::normalize(out.camera.up) * radius;
    out.lights.push_back(l);
  }
}

}  // namespace rayprobe::scene::detail
