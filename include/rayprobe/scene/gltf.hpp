#pragma once
/// \file scene/gltf.hpp
/// read_gltf: a glTF 2.0 file (.gltf or .glb) as a scene of triangles, through tinygltf
/// (CMake target rayprobe::gltf).
///
/// What is loaded and how:
/// * Geometry: every TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN primitive of every mesh reached
///   from the default scene's node tree (the first scene when none is marked default; every root
///   node when the file has no scenes), indexed or not, with the node's world transform (matrix,
///   or translation·rotation·scale) applied. A triangle whose primitive has normals becomes a
///   `patch` (normals transformed by the inverse transpose and normalised), else a flat `polygon`.
///   Where the world transform mirrors (negative determinant) the vertex order is reversed so the
///   front face stays counter-clockwise. POINTS and LINES primitives are skipped with a warning.
///   A triangle is degenerate, and skipped, when |(b−a)×(c−a)| ≤ 1e-12·D² (D the diagonal of
///   its bounding box: the rule of validate.hpp, so every loaded triangle passes validate());
///   the count is reported in one warning.
/// * Materials: see detail/gltf_material.hpp; scene material i is glTF material i, and glTF's
///   default material is appended when a primitive has none.
/// * View: the first perspective camera met in a depth-first walk of the node tree. Its node's
///   world transform gives `from` (the origin), `at` (along −Z, at the distance of the bounding
///   box centre) and `up` (+Y). yfov is the edge-to-edge vertical field of view, while the NFF
///   angle is measured between the centres of the outermost pixels, so
///   angle = 2·atan(tan(yfov/2)·(height−1)/height). The view is square; another aspect ratio is
///   reported in a warning. Without a camera the view frames the bounding box: it looks at the
///   box centre from the direction (1,1,1), up +Y, with a 45° angle, from the distance at which
///   the bounding sphere (radius half the box diagonal) touches the view cone: radius/sin(22.5°).
/// * Lights: KHR_lights_punctual. Point lights at their node's position; spot lights as point
///   lights (warning); directional lights as a point light 100 scene radii away against the
///   light direction (warning). The colour is the light's colour; intensity and range are
///   ignored. A file without lights gets one white light at `from` + radius·`up`.
/// * Errors: a missing or unreadable file is an io_error; a tinygltf error, or a bad index,
///   transform, accessor or buffer view, is a parse_error naming the file (and the mesh and
///   primitive where there is one), e.g.
///   `[rayprobe.gltf] box.gltf: mesh 'Box' (0) primitive 0: index 37 at position 5 is out of
///   range (24 vertices)`; a JSON error carries tinygltf's line and column. Nothing is read
///   outside a buffer. Sparse accessors are read; Draco and meshopt compression are refused;
///   another required extension rayprobe does not know is reported in a warning.
/// * Warnings (tinygltf's own and the conversion's) are passed, one line each, formatted like an
///   error's what(): `[rayprobe.gltf] box.gltf: …`, to the caller's callback; without a callback
///   they are written to std::cerr.

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <iterator>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <tiny_gltf.h>
#include <glm/glm.hpp>
#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "../probe/error.hpp"
#include "detail/gltf_accessor.hpp"
#include "detail/gltf_material.hpp"
#include "detail/gltf_mesh.hpp"
#include "scene.hpp"

namespace rayprobe::scene {

/// Receives one warning, formatted `[rayprobe.gltf] file: message`.
using gltf_warning_handler = std::function<void(const std::string& warning)>;

namespace detail {

/// An image loader that decodes nothing: rayprobe ignores textures.
inline bool gltf_skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                            const unsigned char*, int, void*) {
  return true;
}

/// The whole file as bytes; an io_error when it cannot be read.
inline std::vector<unsigned char> gltf_read_bytes(const std::string& path) {
  location where;
  where.file = path;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    RAYPROBE_THROW(io_error("rayprobe.gltf", "is a directory, not a glTF file", where));
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int e = errno;
    RAYPROBE_THROW(io_error(
        "rayprobe.gltf",
        std::string("cannot open file: ") + (e != 0 ? std::strerror(e) : "unknown reason"), where));
  }
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  std::vector<unsigned char> bytes;
  if (size > 0) {
    bytes.resize(static_cast<std::size_t>(size));
    in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
    bytes.resize(static_cast<std::size_t>(in.gcount()));
  } else {  // not seekable: read to the end
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  if (in.bad()) RAYPROBE_THROW(io_error("rayprobe.gltf", "read error", where));
  return bytes;
}

/// tinygltf's multi-line message as one line: lines joined by "; ", blank lines dropped.
inline std::string gltf_join_lines(const std::string& text) {
  std::string out, line;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    if (i == text.size() || text[i] == '\n') {
      while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
      if (!line.empty()) out += (out.empty() ? "" : "; ") + line;
      line.clear();
    } else {
      line += text[i];
    }
  }
  return out;
}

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

}  // namespace detail

/// Reads a glTF 2.0 file (.gltf or .glb, told apart by the binary magic, else the extension)
/// as a scene of triangles, with the view, lights and materials described above; warnings go
/// to `on_warning` (std::cerr when empty).
inline scene read_gltf(const std::string& path, const gltf_warning_handler& on_warning = {}) {
  using detail::gltf_fail;
  location file_loc;
  file_loc.file = path;
  const auto warn = [&](const std::string& message) {
    const std::string text = error("rayprobe.gltf", message, file_loc).what();
    if (on_warning)
      on_warning(text);
    else
      std::cerr << text << '\n';
  };

  // ---- load -------------------------------------------------------------------------------
  const std::vector<unsigned char> bytes = detail::gltf_read_bytes(path);
  if (bytes.size() > std::numeric_limits<unsigned int>::max())
    gltf_fail(path, "file is larger than 4 GiB, which tinygltf cannot read");
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const bool binary =
      (bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0) || ext == ".glb";
  const std::string base_dir = std::filesystem::path(path).parent_path().string();

  tinygltf::Model model;
  {
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(&detail::gltf_skip_image, nullptr);
    std::string err, tg_warn;
    bool ok = false;
    const auto load = [&] {
      const auto size = static_cast<unsigned int>(bytes.size());
      if (binary)
        return loader.LoadBinaryFromMemory(&model, &err, &tg_warn, bytes.data(), size, base_dir);
      return loader.LoadASCIIFromString(
          &model, &err, &tg_warn, reinterpret_cast<const char*>(bytes.data()), size, base_dir);
    };
#if RAYPROBE_HAS_EXCEPTIONS
    try {
      ok = load();
    } catch (const std::exception& e) {  // e.g. std::bad_alloc inside tinygltf
      ok = false;
      err += std::string("tinygltf failed: ") + e.what();
    }
#else
    ok = load();
#endif
    std::string line;
    for (std::size_t i = 0; i <= tg_warn.size(); ++i) {
      if (i == tg_warn.size() || tg_warn[i] == '\n') {
        if (!line.empty()) warn(line);
        line.clear();
      } else {
        line += tg_warn[i];
      }
    }
    if (!ok || !err.empty()) {
      std::string msg = detail::gltf_join_lines(err);
      if (msg.empty()) msg = "tinygltf could not load the file";
      detail::gltf_fail_loader(path, msg);
    }
  }
  for (const std::string& req : model.extensionsRequired) {
    if (req == "KHR_draco_mesh_compression" || req == "EXT_meshopt_compression" ||
        req == "KHR_meshopt_compression")
      gltf_fail(path, "the file requires " + req + ", which rayprobe cannot decode");
    const bool understood = req == "KHR_materials_transmission" || req == "KHR_materials_ior" ||
                            req == "KHR_lights_punctual" || req == "KHR_mesh_quantization" ||
                            req.find("texture") != std::string::npos;  // textures are ignored
    if (!understood) warn("the file requires " + req + ", which rayprobe ignores");
  }

  scene out;
  out.name = path;

  // ---- materials --------------------------------------------------------------------------
  for (std::size_t i = 0; i < model.materials.size(); ++i) {
    const std::string& n = model.materials[i].name;
    out.materials.push_back(detail::gltf_convert_material(
        model.materials[i],
        "material " + (n.empty() ? std::string() : "'" + n + "' ") + "(" + std::to_string(i) + ")",
        path));
  }
  std::optional<std::uint32_t> default_material;
  const auto material_of = [&](int m) -> std::uint32_t {
    if (m >= 0) return static_cast<std::uint32_t>(m);
    if (!default_material) {
      out.materials.push_back(detail::gltf_default_material());
      default_material = static_cast<std::uint32_t>(out.materials.size() - 1);
    }
    return *default_material;
  };

  // ---- the node tree ----------------------------------------------------------------------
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

  std::vector<std::optional<detail::gltf_mesh>> meshes(model.meshes.size());
  std::vector<char> visited(model.nodes.size(), 0);
  struct pending {
    int node;
    glm::dmat4 parent;
  };
  std::vector<pending> stack;
  for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({*it, glm::dmat4(1.0)});

  detail::gltf_box box;
  std::optional<std::pair<int, glm::dmat4>> camera;  // camera index, world transform
  std::vector<std::pair<int, glm::dmat4>> lights;    // light index, world transform
  std::size_t degenerate = 0, bad_normals = 0;
  bool warned_skin = false, warned_ortho = false;

  while (!stack.empty()) {
    const pending cur = stack.back();
    stack.pop_back();
    if (cur.node < 0 || static_cast<std::size_t>(cur.node) >= model.nodes.size())
      gltf_fail(path, "node " + std::to_string(cur.node) + " does not exist (the file has " +
                          std::to_string(model.nodes.size()) + " nodes)");
    const auto ni = static_cast<std::size_t>(cur.node);
    if (visited[ni])
      gltf_fail(path, "node " + std::to_string(cur.node) +
                          " is reached twice from the scene (the node hierarchy must be a tree)");
    visited[ni] = 1;
    const tinygltf::Node& node = model.nodes[ni];
    const glm::dmat4 world = cur.parent * detail::gltf_local_transform(node, cur.node, path);
    if (!detail::gltf_finite(world))
      gltf_fail(path, "node " + std::to_string(cur.node) + ": world transform is not finite");

    if (node.skin >= 0 && !warned_skin) {
      warn("skins are ignored; meshes are loaded in their rest pose");
      warned_skin = true;
    }
    if (node.camera >= 0) {
      if (static_cast<std::size_t>(node.camera) >= model.cameras.size())
        gltf_fail(path, "node " + std::to_string(cur.node) + ": camera " +
                            std::to_string(node.camera) + " does not exist");
      if (model.cameras[static_cast<std::size_t>(node.camera)].type == "perspective") {
        if (!camera) camera = std::make_pair(node.camera, world);
      } else if (!warned_ortho) {
        warn("camera " + std::to_string(node.camera) +
             " is not a perspective camera; skipped (NFF views are perspective)");
        warned_ortho = true;
      }
    }
    const int light = detail::gltf_node_light(node);
    if (light != -1) {
      if (light < 0 || static_cast<std::size_t>(light) >= model.lights.size())
        gltf_fail(path, "node " + std::to_string(cur.node) + ": KHR_lights_punctual light " +
                            std::to_string(light) + " does not exist");
      lights.emplace_back(light, world);
    }

    if (node.mesh >= 0) {
      const auto mi = static_cast<std::size_t>(node.mesh);
      if (mi >= model.meshes.size())
        gltf_fail(path, "node " + std::to_string(cur.node) + ": mesh " + std::to_string(node.mesh) +
                            " does not exist");
      if (!meshes[mi]) meshes[mi] = detail::gltf_decode_mesh(model, mi, path, warn);
      const glm::dmat3 lin(world);
      const double det = glm::determinant(lin);
      const bool mirror = det < 0.0;
      const glm::dmat3 nmat = det != 0.0 ? glm::inverseTranspose(lin) : glm::dmat3(0.0);
      for (const detail::gltf_primitive& prim : meshes[mi]->primitives) {
        std::vector<vec3> pos(prim.positions.size());
        for (std::size_t i = 0; i < pos.size(); ++i) {
          pos[i] = vec3(world * glm::dvec4(prim.positions[i], 1.0));
          if (!std::isfinite(pos[i].x) || !std::isfinite(pos[i].y) || !std::isfinite(pos[i].z))
            gltf_fail(path, "node " + std::to_string(cur.node) +
                                ": a transformed position is not finite");
        }
        const std::uint32_t mat = material_of(prim.material);
        const std::size_t needed = out.objects.size() + prim.triangles.size();
        if (out.objects.capacity() < needed)
          out.objects.reserve(std::max(needed, 2 * out.objects.capacity()));
        for (const auto& t : prim.triangles) {
          std::array<std::uint32_t, 3> v = t;
          if (mirror) std::swap(v[1], v[2]);
          const vec3 a = pos[v[0]], b = pos[v[1]], c = pos[v[2]];
          const vec3 diag = glm::max(a, glm::max(b, c)) - glm::min(a, glm::min(b, c));
          if (!(glm::length(glm::cross(b - a, c - a)) > 1e-12 * glm::dot(diag, diag))) {
            ++degenerate;
            continue;
          }
          box.add(a);
          box.add(b);
          box.add(c);
          bool smooth = !prim.normals.empty();
          std::vector<vec3> normals;
          if (smooth) {
            for (std::uint32_t k : v) {
              const vec3 n = nmat * prim.normals[k];
              const double len = glm::length(n);
              if (!(len > 0.0) || !std::isfinite(len)) {
                smooth = false;
                break;
              }
              normals.push_back(n / len);
            }
            if (!smooth) ++bad_normals;
          }
          if (smooth)
            out.objects.push_back(object{patch{{a, b, c}, std::move(normals)}, mat});
          else
            out.objects.push_back(object{polygon{{a, b, c}}, mat});
        }
      }
    }
    for (auto it = node.children.rbegin(); it != node.children.rend(); ++it)
      stack.push_back({*it, world});
  }
  if (degenerate > 0)
    warn("skipped " + std::to_string(degenerate) + " degenerate triangle" +
         (degenerate == 1 ? "" : "s") + " (zero area)");
  if (bad_normals > 0)
    warn(std::to_string(bad_normals) + " triangle" + (bad_normals == 1 ? "" : "s") +
         " with a zero normal loaded flat");
  if (out.objects.empty()) warn("the scene has no triangles");

  // ---- view -------------------------------------------------------------------------------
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

  // ---- lights -----------------------------------------------------------------------------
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
  return out;
}

}  // namespace rayprobe::scene
