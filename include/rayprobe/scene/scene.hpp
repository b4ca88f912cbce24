#pragma once
/// \file scene/scene.hpp
/// The scene model shared by the NFF reader/writer, the SPD generators, glTF loading and the
/// testbed: a view, lights, materials and a flat list of exact primitives, each with a stable id
/// (its index in `objects`).

#include <array>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include <glm/vec3.hpp>

namespace rayprobe::scene {

using vec3 = glm::dvec3;  ///< double precision throughout the testbed

/// NFF `v`: viewpoint, look-at point, up vector, full field-of-view angle in degrees (measured
/// between the centres of the outermost pixels, NFF.TXT), hither distance, resolution.
struct view {
  vec3 from{0, 0, 0};
  vec3 at{0, 0, -1};
  vec3 up{0, 1, 0};
  double angle = 45.0;
  double hither = 1e-6;
  int width = 512;
  int height = 512;
};

/// NFF `l`: a positional light; `has_color` when the file gave one.
struct light {
  vec3 position{0, 0, 0};
  vec3 color{1, 1, 1};
  bool has_color = false;
};

/// NFF `f`: colour, diffuse Kd, specular Ks, Phong exponent, transmittance T, index of refraction.
struct material {
  vec3 color{1, 1, 1};
  double kd = 1.0;
  double ks = 0.0;
  double shine = 0.0;
  double t = 0.0;
  double ior = 1.0;
};

/// NFF `s`: sphere.
struct sphere {
  vec3 center{0, 0, 0};
  double radius = 1.0;
};

/// NFF `c`: open-ended cone or cylinder between a base and an apex centre, each with its radius
/// (equal radii: a cylinder).
struct cone {
  vec3 base{0, 0, 0};
  double base_radius = 1.0;
  vec3 apex{0, 1, 0};
  double apex_radius = 1.0;
};

/// NFF `p`: planar polygon with three or more vertices, possibly non-convex.
struct polygon {
  std::vector<vec3> vertices;
};

/// NFF `pp`: polygonal patch, a polygon with a normal per vertex (smooth-shaded).
struct patch {
  std::vector<vec3> vertices;
  std::vector<vec3> normals;
};

/// One primitive of any supported kind.
using shape = std::variant<sphere, cone, polygon, patch>;

/// Kinds in the order of `shape`'s alternatives (shape.index()).
enum class shape_kind : std::uint8_t { sphere = 0, cone = 1, polygon = 2, patch = 3 };

/// Display name of a kind: "sphere", "cone", "polygon", "patch".
inline const char* name(shape_kind k) {
  switch (k) {
    case shape_kind::sphere:
      return "sphere";
    case shape_kind::cone:
      return "cone";
    case shape_kind::polygon:
      return "polygon";
    case shape_kind::patch:
      return "patch";
  }
  return "?";
}

/// An object of the scene: its shape and the index of its material in scene::materials.
struct object {
  shape geometry;
  std::uint32_t material = 0;

  /// The kind of the shape.
  shape_kind kind() const { return static_cast<shape_kind>(geometry.index()); }
};

/// A whole scene; an object's id is its index in `objects`.
struct scene {
  std::string name;  ///< e.g. "tetra:6" or the file name
  view camera;
  vec3 background{0, 0, 0};
  std::vector<light> lights;
  std::vector<material> materials;
  std::vector<object> objects;
};

/// Appends to a scene in the order an SPD program outputs: the current material (the last `f`)
/// applies to the objects added after it.
class builder {
 public:
  explicit builder(scene& s) : s_(s) {}
  void set_view(const view& v) { s_.camera = v; }
  void set_background(const vec3& c) { s_.background = c; }
  void add_light(const light& l) { s_.lights.push_back(l); }
  /// Starts a new current material (NFF `f`).
  void set_material(const material& m) {
    s_.materials.push_back(m);
    current_ = static_cast<std::uint32_t>(s_.materials.size() - 1);
    has_material_ = true;
  }
  /// Adds an object with the current material (a default one if none was set yet).
  void add(shape g) {
    if (!has_material_) set_material(material{});
    s_.objects.push_back(object{std::move(g), current_});
  }
  scene& target() { return s_; }

 private:
  scene& s_;
  std::uint32_t current_ = 0;
  bool has_material_ = false;
};

}  // namespace rayprobe::scene
