#pragma once
/// \file examples/cli/commands.hpp
/// The subcommands of the rayprobe program. Each adds itself, its options bound to variables of
/// its own, to the program's CLI11 app and returns what runs it once the command line is parsed:
/// that returns the exit code, and throws command_line_error for a usage mistake (exit 2) and
/// rayprobe::error for a failure (exit 1). To add one: write `command add_<name>(CLI::App&)`
/// and list it in main.cpp.

#include <functional>

#include <CLI/CLI.hpp>

namespace rayprobe::cli {

/// A subcommand added to the program: its CLI11 app and its entry point.
struct command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

/// `rayprobe scene`: writes an SPD scene as NFF or POV-Ray, or describes a scene file.
command add_scene(CLI::App& program);

/// `rayprobe run`: the minimum test output of RSAs on scenes (the main job).
command add_run(CLI::App& program);

/// `rayprobe measure -- CMD ARGS…`: the protocol over a renderer whose render is a whole process.
command add_measure(CLI::App& program);

/// `rayprobe compare A.json B.json`: the §7 comparison of two RSAs' rows, scene by scene.
command add_compare(CLI::App& program);

}  // namespace rayprobe::cli
