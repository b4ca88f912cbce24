#pragma once
/// \file scene/detail/gltf_nodes.hpp
/// The glTF reader's walk of the node tree: world transforms, the triangles of every mesh
/// instance (mirrored transforms reversed, degenerate triangles skipped, normals transformed),
/// the first perspective camera and the KHR_lights_punctual lights met.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <tiny_gltf.h>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "../scene.hpp"
#include "gltf_accessor.hpp"
#include "gltf_material.hpp"
#include "gltf_mesh.hpp"

namespace rayprobe::scene::detail {

/// True when every element of m is finite.
inline bool gltf_finite(const glm::dmat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

/// The local transform of node `index`: its matrix, or T·R·S.
inline glm::dmat4 gltf_local_transform(const tinygltf::Node& n, int index,
                                       const std::string& path) {
  const std::string what = "node " + std::to_string(index);
  glm::dmat4 m(1.0);
  if (!n.matrix.empty()) {
    if (n.matrix.size() != 16)
      gltf_fail(path,
                what + ": matrix has " + std::to_string(n.matrix.size()) + " numbers, expected 16");
    m = glm::make_mat4(n.matrix.data());  // both column-major
  } else {
    if (!n.translation.empty() && n.translation.size() != 3)
      gltf_fail(path, what + ": translation has " + std::to_string(n.translation.size()) +
                          " numbers, expected 3");
    if (!n.rotation.empty() && n.rotation.size() != 4)
      gltf_fail(path, what + ": rotation has " + std::to_string(n.rotation.size()) +
                          " numbers, expected 4");
    if (!n.scale.empty() && n.scale.size() != 3)
      gltf_fail(path,
                what + ": scale has " + std::to_string(n.scale.size()) + " numbers, expected 3");
    if (!n.translation.empty())
      m = glm::translate(m, vec3(n.translation[0], n.translation[1], n.translation[2]));
    if (!n.rotation.empty()) {
      // glTF stores (x, y, z, w); GLM's constructor takes (w, x, y, z).
      glm::dquat q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
      const double len = glm::length(q);
      if (!(len > 0.0) || !std::isfinite(len))
        gltf_fail(path, what + ": rotation is not a valid quaternion");
      m = m * glm::mat4_cast(q / len);
    }
    if (!n.scale.empty()) m = glm::scale(m, vec3(n.scale[0], n.scale[1], n.scale[2]));
  }
  if (!gltf_finite(m)) gltf_fail(path, what + ": transform is not finite");
  return m;
}

/// The node index KHR_lights_punctual attaches to `n`, or -1.
inline int gltf_node_light(const tinygltf::Node& n) {
  const auto it = n.extensions.find("KHR_lights_punctual");
  if (it == n.extensions.end() || !it->second.IsObject() || !it->second.Has("light")) return -1;
  const tinygltf::Value& v = it->second.Get("light");
  return v.IsNumber() ? v.GetNumberAsInt() : -2;
}

/// Axis-aligned box of the loaded vertices.
struct gltf_box {
  vec3 lo{std::numeric_limits<double>::infinity()};
  vec3 hi{-std::numeric_limits<double>::infinity()};
  bool empty() const { return !(lo.x <= hi.x); }
  void add(const vec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  vec3 center() const { return empty() ? vec3(0) : 0.5 * (lo + hi); }
  /// Half the diagonal; 1 for an empty or point-like box.
  double radius() const {
    const double r = empty() ? 0.0 : 0.5 * glm::length(hi - lo);
    return r > 0.0 ? r : 1.0;
  }
};

/// The root nodes to load: the default scene's (the first scene when none is marked default),
/// or every node that is no other's child when the file has no scenes.
inline std::vector<int> gltf_roots(const tinygltf::Model& model, const std::string& path,
                                   const std::function<void(const std::string&)>& warn) {
  std::vector<int> roots;
  if (!model.scenes.empty()) {
    const int si = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (static_cast<std::size_t>(si) >= model.scenes.size())
      gltf_fail(path, "default scene " + std::to_string(si) + " does not exist");
    roots = model.scenes[static_cast<std::size_t>(si)].nodes;
  } else if (!model.nodes.empty()) {
    warn("the file has no scenes; loading every root node");
    std::vector<char> is_child(model.nodes.size(), 0);
    for (const tinygltf::Node& n : model.nodes)
      for (int c : n.children)
        if (c >= 0 && static_cast<std::size_t>(c) < model.nodes.size())
          is_child[static_cast<std::size_t>(c)] = 1;
    for (std::size_t i = 0; i < model.nodes.size(); ++i)
      if (!is_child[i]) roots.push_back(static_cast<int>(i));
  }
  return roots;
}

/// One depth-first walk of the node tree, adding triangles to `out` and noting the camera and
/// lights it meets.
class gltf_walk {
 public:
  gltf_walk(const tinygltf::Model& model, const std::string& path, scene& out,
            const std::function<void(const std::string&)>& warn)
      : model_(model),
        path_(path),
        out_(out),
        warn_(warn),
        meshes_(model.meshes.size()),
        visited_(model.nodes.size(), 0) {}

  /// Walks the trees under `roots`, then warns of what it skipped.
  void run(const std::vector<int>& roots) {
    std::vector<pending> stack;
    for (auto it = roots.rbegin(); it != roots.rend(); ++it)
      stack.push_back({*it, glm::dmat4(1.0)});
    while (!stack.empty()) {
      const pending cur = stack.back();
      stack.pop_back();
      const glm::dmat4 world = visit(cur);
      const tinygltf::Node& node = model_.nodes[static_cast<std::size_t>(cur.node)];
      for (auto it = node.children.rbegin(); it != node.children.rend(); ++it)
        stack.push_back({*it, world});
    }
    if (degenerate_ > 0)
      warn_("skipped " + std::to_string(degenerate_) + " degenerate triangle" +
            (degenerate_ == 1 ? "" : "s") + " (zero area)");
    if (bad_normals_ > 0)
      warn_(std::to_string(bad_normals_) + " triangle" + (bad_normals_ == 1 ? "" : "s") +
            " with a zero normal loaded flat");
    if (out_.objects.empty()) warn_("the scene has no triangles");
  }

  const gltf_box& box() const { return box_; }
  /// The first perspective camera met: its index and world transform.
  const std::optional<std::pair<int, glm::dmat4>>& camera() const { return camera_; }
  /// Every light met: its index and its node's world transform.
  const std::vector<std::pair<int, glm::dmat4>>& lights() const { return lights_; }

 private:
  struct pending {
    int node;
    glm::dmat4 parent;
  };

  [[noreturn]] void fail(int node, const std::string& message) const {
    gltf_fail(path_, "node " + std::to_string(node) + message);
  }

  /// One node: its world transform, and what it carries (camera, light, mesh).
  glm::dmat4 visit(const pending& cur) {
    if (cur.node < 0 || static_cast<std::size_t>(cur.node) >= model_.nodes.size())
      fail(cur.node,
           " does not exist (the file has " + std::to_string(model_.nodes.size()) + " nodes)");
    const auto ni = static_cast<std::size_t>(cur.node);
    if (visited_[ni])
      fail(cur.node, " is reached twice from the scene (the node hierarchy must be a tree)");
    visited_[ni] = 1;
    const tinygltf::Node& node = model_.nodes[ni];
    const glm::dmat4 world = cur.parent * gltf_local_transform(node, cur.node, path_);
    if (!gltf_finite(world)) fail(cur.node, ": world transform is not finite");
    if (node.skin >= 0 && !warned_skin_) {
      warn_("skins are ignored; meshes are loaded in their rest pose");
      warned_skin_ = true;
    }
    if (node.camera >= 0) note_camera(cur.node, node.camera, world);
    const int light = gltf_node_light(node);
    if (light != -1) {
      if (light < 0 || static_cast<std::size_t>(light) >= model_.lights.size())
        fail(cur.node, ": KHR_lights_punctual light " + std::to_string(light) + " does not exist");
      lights_.emplace_back(light, world);
    }
    if (node.mesh >= 0) add_mesh(cur.node, node.mesh, world);
    return world;
  }

  void note_camera(int node, int index, const glm::dmat4& world) {
    if (static_cast<std::size_t>(index) >= model_.cameras.size())
      fail(node, ": camera " + std::to_string(index) + " does not exist");
    if (model_.cameras[static_cast<std::size_t>(index)].type == "perspective") {
      if (!camera_) camera_ = std::make_pair(index, world);
    } else if (!warned_ortho_) {
      warn_("camera " + std::to_string(index) +
            " is not a perspective camera; skipped (NFF views are perspective)");
      warned_ortho_ = true;
    }
  }

  /// The material index of a primitive: its own, or glTF's default material (appended once).
  std::uint32_t material_of(int m) {
    if (m >= 0) return static_cast<std::uint32_t>(m);
    if (!default_material_) {
      out_.materials.push_back(gltf_default_material());
      default_material_ = static_cast<std::uint32_t>(out_.materials.size() - 1);
    }
    return *default_material_;
  }

  /// Mesh `mesh` (decoded once) under the transform `world`.
  void add_mesh(int node, int mesh, const glm::dmat4& world) {
    const auto mi = static_cast<std::size_t>(mesh);
    if (mi >= model_.meshes.size())
      fail(node, ": mesh " + std::to_string(mesh) + " does not exist");
    if (!meshes_[mi]) meshes_[mi] = gltf_decode_mesh(model_, mi, path_, warn_);
    for (const gltf_primitive& prim : meshes_[mi]->primitives) add_primitive(node, prim, world);
  }

  void add_primitive(int node, const gltf_primitive& prim, const glm::dmat4& world) {
    const glm::dmat3 lin(world);
    const double det = glm::determinant(lin);
    const bool mirror = det < 0.0;
    const glm::dmat3 nmat = det != 0.0 ? glm::inverseTranspose(lin) : glm::dmat3(0.0);
    std::vector<vec3> pos(prim.positions.size());
    for (std::size_t i = 0; i < pos.size(); ++i) {
      pos[i] = vec3(world * glm::dvec4(prim.positions[i], 1.0));
      if (!std::isfinite(pos[i].x) || !std::isfinite(pos[i].y) || !std::isfinite(pos[i].z))
        fail(node, ": a transformed position is not finite");
    }
    const std::uint32_t mat = material_of(prim.material);
    const std::size_t needed = out_.objects.size() + prim.triangles.size();
    if (out_.objects.capacity() < needed)
      out_.objects.reserve(std::max(needed, 2 * out_.objects.capacity()));
    for (const auto& t : prim.triangles) {
      std::array<std::uint32_t, 3> v = t;
      if (mirror) std::swap(v[1], v[2]);
      add_triangle(pos, prim.normals, nmat, v, mat);
    }
  }

  /// One triangle: skipped when degenerate, a patch when it has usable normals, else a polygon.
  void add_triangle(const std::vector<vec3>& pos, const std::vector<vec3>& prim_normals,
                    const glm::dmat3& nmat, const std::array<std::uint32_t, 3>& v,
                    std::uint32_t mat) {
    const vec3 a = pos[v[0]], b = pos[v[1]], c = pos[v[2]];
    const vec3 diag = glm::max(a, glm::max(b, c)) - glm::min(a, glm::min(b, c));
    if (!(glm::length(glm::cross(b - a, c - a)) > 1e-12 * glm::dot(diag, diag))) {
      ++degenerate_;
      return;
    }
    box_.add(a);
    box_.add(b);
    box_.add(c);
    bool smooth = !prim_normals.empty();
    std::vector<vec3> normals;
    if (smooth) {
      for (std::uint32_t k : v) {
        const vec3 n = nmat * prim_normals[k];
        const double len = glm::length(n);
        if (!(len > 0.0) || !std::isfinite(len)) {
          smooth = false;
          break;
        }
        normals.push_back(n / len);
      }
      if (!smooth) ++bad_normals_;
    }
    if (smooth)
      out_.objects.push_back(object{patch{{a, b, c}, std::move(normals)}, mat});
    else
      out_.objects.push_back(object{polygon{{a, b, c}}, mat});
  }

  const tinygltf::Model& model_;
  const std::string& path_;
  scene& out_;
  const std::function<void(const std::string&)>& warn_;
  std::vector<std::optional<gltf_mesh>> meshes_;
  std::vector<char> visited_;
  gltf_box box_;
  std::optional<std::pair<int, glm::dmat4>> camera_;
  std::vector<std::pair<int, glm::dmat4>> lights_;
  std::optional<std::uint32_t> default_material_;
  std::size_t degenerate_ = 0, bad_normals_ = 0;
  bool warned_skin_ = false, warned_ortho_ = false;
};

}  // namespace rayprobe::scene::detail
