#pragma once
/// \file examples/cli/commands.hpp
/// The subcommands of the rayprobe program. Each takes the arguments after its name and returns
/// the exit code; it throws command_line_error for a usage mistake (exit 2) and rayprobe::error
/// for a failure (exit 1). To add one: write `int run_<name>(const std::vector<std::string>&)`
/// and list it in commands().

#include <string>
#include <vector>

namespace rayprobe::cli {

/// One subcommand: its name, a one-line summary for `rayprobe --help`, and its entry point.
struct command {
  const char* name;
  const char* summary;
  int (*run)(const std::vector<std::string>& args);
};

/// Every subcommand, in the order `rayprobe --help` lists them.
const std::vector<command>& commands();

/// `rayprobe scene`: writes an SPD scene as NFF or POV-Ray, or describes a scene file.
int run_scene(const std::vector<std::string>& args);

/// `rayprobe run`: the minimum test output of RSAs on scenes (the main job).
int run_run(const std::vector<std::string>& args);

/// `rayprobe measure -- CMD ARGS…`: the protocol over a renderer whose render is a whole process.
int run_measure(const std::vector<std::string>& args);

/// `rayprobe compare A.json B.json`: the §7 comparison of two RSAs' rows, scene by scene.
int run_compare(const std::vector<std::string>& args);

}  // namespace rayprobe::cli
