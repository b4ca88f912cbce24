// rayprobe: the command-line driver. `rayprobe <command> [options]`; see `rayprobe --help`.
//
// Exit codes: 0 success, 1 an error in the work itself (a rayprobe::error: unreadable or
// malformed input, a failed write), 2 a mistake on the command line (printed with the usage).

#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include <rayprobe/probe/error.hpp>

#include "args.hpp"
#include "commands.hpp"

namespace rayprobe::cli {

const std::vector<command>& commands() {
  static const std::vector<command> list = {
      {"scene", "write an SPD scene as NFF or POV-Ray, or describe a scene file (--info)",
       &run_scene},
      {"run", "measure RSAs on scenes: the minimum test output (13 figures) per scene and RSA",
       &run_run},
      {"measure", "measure a renderer process instrumented with the probe: rayprobe measure [options] -- CMD ARGS...",
       &run_measure},
      {"compare", "compare two RSAs from two `run --json` files (docs/method.md §7)", &run_compare},
  };
  return list;
}

namespace {

std::string program_usage() {
  std::string s =
      "usage: rayprobe <command> [options]\n"
      "       rayprobe <command> --help\n"
      "       rayprobe --help\n";
  return s;
}

std::string program_help() {
  std::string s = program_usage();
  s += "\nrayprobe measures ray shooting algorithms by the method of Havran & Purgathofer (2003).\n"
       "\ncommands:\n";
  for (const command& c : commands()) {
    std::string name = c.name;
    s += "  " + name + std::string(name.size() < 10 ? 10 - name.size() : 1, ' ') + c.summary + "\n";
  }
  return s;
}

int run(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "rayprobe: no command given\n" << program_usage();
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    std::cout << program_help();
    return 0;
  }
  const std::vector<std::string> args(argv + 2, argv + argc);
  for (const command& c : commands()) {
    if (name != c.name) continue;
    try {
      return c.run(args);
    } catch (const command_line_error& e) {
      std::cerr << "rayprobe " << name << ": " << e.message() << '\n';
      if (!e.usage().empty()) std::cerr << e.usage() << "(see 'rayprobe " << name << " --help')\n";
      return 2;
    }
  }
  std::cerr << "rayprobe: unknown " << (name.size() > 1 && name[0] == '-' ? "option" : "command")
            << " '" << name << "'\n"
            << program_help();
  return 2;
}

}  // namespace
}  // namespace rayprobe::cli

int main(int argc, char** argv) {
  try {
    return rayprobe::cli::run(argc, argv);
  } catch (const rayprobe::error& e) {
    std::cerr << e.what() << '\n';
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "rayprobe: " << e.what() << '\n';
    return 1;
  }
}
