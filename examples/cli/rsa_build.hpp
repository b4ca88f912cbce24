#pragma once
/// \file examples/cli/rsa_build.hpp
/// The RSAs `rayprobe run` can measure: the reference RSAs of the registry and, when the program
/// is built with the Embree adapter, Embree's three modes (embree, embree-user, embree-bvh).

#include <memory>
#include <string>
#include <vector>

#include <rayprobe/scene/prepared.hpp>
#include <rayprobe/scene/scene.hpp>
#include <rayprobe/tp/experiment.hpp>

namespace rayprobe::cli {

/// Builds the RSA named by `spec` with what it can observe; `threads` is the TP's thread count
/// (Embree's device gets as many build threads; 0: its default).
tp::rsa_under_test build_rsa(const std::string& spec, const scene::scene& s,
                             const std::shared_ptr<const scene::prepared_scene>& prepared,
                             unsigned threads);

/// The names build_rsa() knows, for help texts.
std::vector<std::string> known_rsas();

}  // namespace rayprobe::cli
