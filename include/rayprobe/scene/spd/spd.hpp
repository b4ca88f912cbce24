#pragma once
/// \file scene/spd/spd.hpp
/// The registry of the SPD generators: each scene's name, generator, and the size and object
/// count of the 1987 paper (Haines, "A proposal for standard graphics environments").

#include <charconv>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "../../probe/error.hpp"
#include "../scene.hpp"
#include "balls.hpp"
#include "gears.hpp"
#include "jacks.hpp"
#include "lattice.hpp"
#include "mount.hpp"
#include "rings.hpp"
#include "sombrero.hpp"
#include "teapot.hpp"
#include "tetra.hpp"
#include "tree.hpp"

namespace rayprobe::scene::spd {

/// One SPD scene: its name, its generator, the paper's size factor and object count.
struct entry {
  const char* name;           ///< "balls", "gears", ...
  scene (*make)(int);         ///< the generator, taking the size factor
  int paper_size;             ///< the size factor of the paper's scene
  std::size_t paper_objects;  ///< objects the generator makes at paper_size
  int max_size;               ///< the largest size factor the generator accepts
};

/// The SPD scenes, in the order balls gears jacks lattice mount rings sombrero teapot tetra tree.
inline const std::vector<entry>& catalogue() {
  static const std::vector<entry> table = {
      {"balls", &balls, 4, 7382, 7},       {"gears", &gears, 4, 9345, 61},
      {"jacks", &jacks, 4, 5265, 8},       {"lattice", &lattice, 12, 8281, 202},
      {"mount", &mount, 6, 8196, 11},      {"rings", &rings, 7, 8401, 118},
      {"sombrero", &sombrero, 2, 7938, 8}, {"teapot", &teapot, 12, 9264, 718},
      {"tetra", &tetra, 6, 4096, 12},      {"tree", &tree, 11, 8191, 23},
  };
  return table;
}

/// The catalogue's entry named `name`, or nullptr.
inline const entry* find(std::string_view name) {
  for (const entry& e : catalogue())
    if (name == e.name) return &e;
  return nullptr;
}

/// The catalogue's names, comma-separated: "balls, gears, ..., tree".
inline std::string names() {
  std::string valid;
  for (const entry& e : catalogue()) valid += (valid.empty() ? "" : ", ") + std::string(e.name);
  return valid;
}

/// The scene `name` of the catalogue at size factor `size`; usage_error for an unknown name or a
/// size the generator refuses.
inline scene generate(std::string_view name, int size) {
  if (const entry* e = find(name)) return e->make(size);
  RAYPROBE_THROW(usage_error("rayprobe.spd", "unknown SPD scene '" + std::string(name) +
                                                 "'; valid scenes are " + names()));
}

/// A catalogue scene at a size factor, as "name" or "name:size" names it.
struct sized_name {
  const entry* scene = nullptr;  ///< never nullptr once parsed
  int size = 0;                  ///< the size factor (the paper's where the text gave none)
  /// "name:size".
  std::string text() const { return std::string(scene->name) + ":" + std::to_string(size); }
};

/// Reads "name" or "name:size": usage_error from `who`, naming the text, for an unknown name or
/// a size that is not a whole number from 1 to the generator's largest.
inline sized_name parse_sized_name(std::string_view text, const char* who = "rayprobe.spd") {
  const std::size_t colon = text.find(':');
  const std::string_view name = text.substr(0, colon);
  sized_name out;
  out.scene = find(name);
  if (!out.scene)
    RAYPROBE_THROW(usage_error(who, "unknown SPD scene '" + std::string(name) + "' in '" +
                                        std::string(text) + "'; valid scenes are " + names()));
  out.size = out.scene->paper_size;
  if (colon == std::string_view::npos) return out;
  const std::string_view digits = text.substr(colon + 1);
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), out.size);
  if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size() || out.size < 1 ||
      out.size > out.scene->max_size)
    RAYPROBE_THROW(usage_error(who, "the size '" + std::string(digits) + "' of '" +
                                        std::string(text) + "' is not a whole number from 1 to " +
                                        std::to_string(out.scene->max_size)));
  return out;
}

/// The scene a parsed name names.
inline scene generate(const sized_name& n) { return n.scene->make(n.size); }

}  // namespace rayprobe::scene::spd
