#pragma once
/// \file scene/detail/gltf_load.hpp
/// The glTF reader's first step: the file's bytes through tinygltf into a model, its warnings
/// passed on and its errors made rayprobe's; required extensions checked.

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "../../probe/error.hpp"
#include "gltf_accessor.hpp"

namespace rayprobe::scene::detail {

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

/// The file at `path` as a tinygltf model (.gltf or .glb told apart by the binary magic, else the
/// extension); tinygltf's warnings go to `warn` one line each; a parse_error for what it cannot
/// load or for a required extension rayprobe cannot decode.
inline tinygltf::Model gltf_load_model(const std::string& path,
                                       const std::function<void(const std::string&)>& warn) {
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
  return model;
}

}  // namespace rayprobe::scene::detail
