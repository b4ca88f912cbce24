#include "scene_files.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstddef>
#include <fstream>
#include <iomanip>
#include <sstream>

#include <rayprobe/probe/error.hpp>
#include <rayprobe/scene/aabb.hpp>
#include <rayprobe/scene/nff.hpp>

#if defined(RAYPROBE_HAVE_GLTF) && RAYPROBE_HAVE_GLTF
#include <rayprobe/scene/gltf.hpp>
#endif

namespace rayprobe::cli {

namespace {

std::string lower_extension(const std::string& path) {
  const std::size_t slash = path.find_last_of("/\\");
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string ext = path.substr(dot);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::string fmt(const scene::vec3& v) {
  std::ostringstream os;
  os << std::setprecision(6) << '(' << v.x << ", " << v.y << ", " << v.z << ')';
  return os.str();
}

}  // namespace

std::string scene_file_format(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".gltf" || ext == ".glb") return "glTF";
  std::ifstream in(path, std::ios::binary);
  char magic[4] = {0, 0, 0, 0};
  if (in.read(magic, 4) && std::string(magic, 4) == "glTF") return "glTF";
  return "NFF";
}

scene::scene load_scene_file(const std::string& path) {
  if (scene_file_format(path) == "glTF") {
#if defined(RAYPROBE_HAVE_GLTF) && RAYPROBE_HAVE_GLTF
    return scene::read_gltf(path);
#else
    location where;
    where.file = path;
    RAYPROBE_THROW(usage_error("rayprobe.cli",
                               "this rayprobe was built without glTF support (tinygltf)", where));
#endif
  }
  return scene::read_nff_file(path);
}

void describe_scene(const scene::scene& s, const std::string& format, std::ostream& out) {
  out << "scene: " << s.name << " (" << format << ")\n";
  out << "objects: " << s.objects.size() << '\n';
  std::array<std::size_t, 4> counts{};
  for (const scene::object& o : s.objects) ++counts[static_cast<std::size_t>(o.kind())];
  for (std::size_t k = 0; k < counts.size(); ++k)
    if (counts[k] != 0)
      out << "  " << scene::name(static_cast<scene::shape_kind>(k)) << ": " << counts[k] << '\n';
  const scene::aabb box = scene::bounds(s);
  if (box.empty())
    out << "bounding box: empty\n";
  else
    out << "bounding box: " << fmt(box.lo) << " to " << fmt(box.hi) << '\n';
  out << "lights: " << s.lights.size() << '\n';
  for (const scene::light& l : s.lights) {
    out << "  at " << fmt(l.position);
    if (l.has_color) out << " colour " << fmt(l.color);
    out << '\n';
  }
  const scene::view& v = s.camera;
  out << "view: from " << fmt(v.from) << " at " << fmt(v.at) << " up " << fmt(v.up) << '\n'
      << "  angle " << v.angle << " hither " << v.hither << " resolution " << v.width << 'x'
      << v.height << '\n';
  out << "background: " << fmt(s.background) << '\n';
  out << "materials: " << s.materials.size() << '\n';
}

}  // namespace rayprobe::cli
