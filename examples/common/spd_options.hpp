#pragma once
// The options of the programs that run RSAs on the SPD scenes: scenes as "name[:size]" (read by
// scene::spd::parse_sized_name, the one reader of that form) and RSA specs ("kdtree",
// "grid:rule=woo,D=1"), each checked while the command line is read, so that a mistake is a
// usage error naming the option.

#include <rayprobe/probe/error.hpp>
#include <rayprobe/rsa/registry.hpp>
#include <rayprobe/rsa/settings.hpp>
#include <rayprobe/scene/spd/spd.hpp>

#include <string>
#include <vector>

#include "options.hpp"

namespace rayprobe::options {

/// Accepts what scene::spd::parse_sized_name reads; its message otherwise.
inline CLI::Validator sized_scene_name() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        try {
          (void)scene::spd::parse_sized_name(text);
          return {};
        } catch (const rayprobe::error& e) {
          return e.what();
        }
      },
      "NAME[:SIZE]");
}

/// Accepts an RSA spec whose form is sound and whose RSA rsa::build knows (the RSA's own keys
/// are checked when it is built); the reason otherwise.
inline CLI::Validator rsa_spec() {
  return CLI::Validator(
      [](std::string& spec) -> std::string {
        try {
          const rsa::settings set(spec);
          for (const std::string& k : rsa::known())
            if (k == set.name()) return {};
          std::string list;
          for (const std::string& k : rsa::known()) list += (list.empty() ? "" : ", ") + k;
          return "unknown RSA '" + set.name() + "' in '" + spec + "'; known RSAs are " + list;
        } catch (const rayprobe::error& e) {
          return e.what();
        }
      },
      "SPEC");
}

/// Scenes "name[:size]": a comma-separated list, and the option may be given again.
inline CLI::Option* add_scenes(CLI::App& app, std::vector<std::string>& specs,
                               const std::string& help, const std::string& name = "--scenes") {
  return app.add_option(name, specs, help)
      ->delimiter(',')
      ->allow_extra_args(false)
      ->check(sized_scene_name());
}

/// Scenes "name[:size]" as the program's positional arguments.
inline CLI::Option* add_scene_arguments(CLI::App& app, std::vector<std::string>& specs,
                                        const std::string& help) {
  return app.add_option("scene", specs, help)->check(sized_scene_name());
}

/// The scenes `specs` name (already checked), or, when there are none, the ten SPD scenes at the
/// paper's sizes.
inline std::vector<scene::spd::sized_name> sized_scenes(const std::vector<std::string>& specs) {
  std::vector<scene::spd::sized_name> out;
  for (const std::string& s : specs) out.push_back(scene::spd::parse_sized_name(s));
  if (specs.empty())
    for (const scene::spd::entry& e : scene::spd::catalogue()) out.push_back({&e, e.paper_size});
  return out;
}

/// One RSA spec.
inline CLI::Option* add_rsa(CLI::App& app, std::string& spec, const std::string& help,
                            const std::string& name = "--rsa") {
  return app.add_option(name, spec, help)->check(rsa_spec())->capture_default_str();
}

/// RSA specs, the option given once per spec (a spec holds commas: "grid:rule=woo,D=1").
inline CLI::Option* add_rsas(CLI::App& app, std::vector<std::string>& specs,
                             const std::string& help, const std::string& name = "--rsa") {
  return app.add_option(name, specs, help)->allow_extra_args(false)->check(rsa_spec());
}

}  // namespace rayprobe::options
