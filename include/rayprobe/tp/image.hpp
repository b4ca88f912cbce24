#pragma once
/// \file tp/image.hpp
/// An RGB image of linear floats and its output: PNG through Debian's libstb when the build has
/// it (RAYPROBE_HAVE_STB), binary PPM always.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "../probe/error.hpp"

#if defined(RAYPROBE_HAVE_STB) && RAYPROBE_HAVE_STB
#include <stb_image_write.h>
#define RAYPROBE_TP_HAVE_PNG 1
#else
#define RAYPROBE_TP_HAVE_PNG 0
#endif

namespace rayprobe::tp {

/// A width × height RGB image, row 0 at the top, three floats per pixel (0 = black, 1 = white).
struct image {
  int width = 0;
  int height = 0;
  std::vector<float> rgb;

  /// The three channels of pixel (x, y).
  float* at(int x, int y) { return &rgb[3 * (static_cast<std::size_t>(y) * width + x)]; }
  const float* at(int x, int y) const {
    return &rgb[3 * (static_cast<std::size_t>(y) * width + x)];
  }
};

/// Whether PNG output is available in this build.
inline constexpr bool have_png = RAYPROBE_TP_HAVE_PNG != 0;

/// The extension write_image() prefers: ".png" with libstb, ".ppm" without.
inline const char* preferred_image_extension() { return have_png ? ".png" : ".ppm"; }

/// 8-bit channels of the image, clamped to [0, 1] and rounded (NaN as 0).
inline std::vector<unsigned char> to_bytes(const image& img) {
  std::vector<unsigned char> out(img.rgb.size());
  for (std::size_t i = 0; i < img.rgb.size(); ++i) {
    const float v = img.rgb[i];
    const float c = v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f;  // NaN fails v > 0
    out[i] = static_cast<unsigned char>(std::lround(c * 255.0f));
  }
  return out;
}

/// Writes the image as binary PPM (P6); io_error when the file cannot be written.
inline void write_ppm(const image& img, const std::string& path) {
  const std::vector<unsigned char> bytes = to_bytes(img);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) RAYPROBE_THROW(rayprobe::io_error("rayprobe.image", "cannot open for writing", {path}));
  const int head = std::fprintf(f, "P6\n%d %d\n255\n", img.width, img.height);
  const bool ok = head > 0 && std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  if (std::fclose(f) != 0 || !ok)
    RAYPROBE_THROW(rayprobe::io_error("rayprobe.image", "write failed", {path}));
}

/// Writes the image as PNG; usage_error when this build has no libstb, io_error on failure.
inline void write_png(const image& img, const std::string& path) {
#if RAYPROBE_TP_HAVE_PNG
  const std::vector<unsigned char> bytes = to_bytes(img);
  if (!stbi_write_png(path.c_str(), img.width, img.height, 3, bytes.data(), 3 * img.width))
    RAYPROBE_THROW(rayprobe::io_error("rayprobe.image", "PNG write failed", {path}));
#else
  (void)img;
  RAYPROBE_THROW(rayprobe::usage_error(
      "rayprobe.image", "this build has no PNG output (libstb); write a .ppm", {path}));
#endif
}

/// Writes the image in the format of the path's extension: ".png" or ".ppm"; usage_error for
/// any other.
inline void write_image(const image& img, const std::string& path) {
  auto ends_with = [&](const char* ext) {
    const std::string e(ext);
    if (path.size() < e.size()) return false;
    std::string tail = path.substr(path.size() - e.size());
    std::transform(tail.begin(), tail.end(), tail.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return tail == e;
  };
  if (img.width <= 0 || img.height <= 0 ||
      img.rgb.size() != 3 * static_cast<std::size_t>(img.width) * img.height)
    RAYPROBE_THROW(
        rayprobe::usage_error("rayprobe.image", "the image has no pixels or a wrong size", {path}));
  if (ends_with(".png")) return write_png(img, path);
  if (ends_with(".ppm")) return write_ppm(img, path);
  RAYPROBE_THROW(rayprobe::usage_error("rayprobe.image",
                                       "unknown image extension (use .png or .ppm)", {path}));
}

}  // namespace rayprobe::tp
