#include "run_specs.hpp"

#include <rayprobe/scene/spd/spd.hpp>

#include <rayprobe/probe/error.hpp>
#include "scene_files.hpp"

namespace rayprobe::cli {

namespace {
std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}
bool looks_like_file(const std::string& s) {
  return s.find('/') != std::string::npos || s.find(".nff") != std::string::npos ||
         s.find(".gltf") != std::string::npos || s.find(".glb") != std::string::npos;
}
}  // namespace

std::string paper_scene_list() {
  std::string s;
  for (const auto& e : scene::spd::catalogue())
    s += (s.empty() ? "" : ",") + std::string(e.name) + ":" + std::to_string(e.paper_size);
  return s;
}

std::vector<scene_spec> parse_scene_list(const std::string& list) {
  std::vector<scene_spec> out;
  for (const std::string& item : split(list, ',')) {
    if (item.empty())
      RAYPROBE_THROW(usage_error("rayprobe.run", "empty item in the scene list '" + list + "'"));
    if (looks_like_file(item)) {
      out.push_back({item, true, {}});
      continue;
    }
    out.push_back({item, false, scene::spd::parse_sized_name(item, "rayprobe.run")});
  }
  return out;
}

scene::scene load_scene_spec(const scene_spec& s) {
  if (!s.is_file) return scene::spd::generate(s.spd);
  scene::scene sc = load_scene_file(s.text);
  sc.name = s.text;
  return sc;
}

std::vector<std::string> parse_rsa_list(const std::string& list) {
  std::vector<std::string> out;
  for (const std::string& item : split(list, ',')) {
    if (item.empty())
      RAYPROBE_THROW(usage_error("rayprobe.run", "empty item in the RSA list '" + list + "'"));
    const bool continuation =
        item.find(':') == std::string::npos && item.find('=') != std::string::npos;
    if (continuation) {
      if (out.empty())
        RAYPROBE_THROW(usage_error(
            "rayprobe.run", "the RSA list '" + list + "' starts with a setting '" + item + "'"));
      out.back() += "," + item;
    } else {
      out.push_back(item);
    }
  }
  return out;
}

}  // namespace rayprobe::cli
