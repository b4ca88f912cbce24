// rayprobe: the command-line driver. `rayprobe <command> [options]`; see `rayprobe --help`.
//
// Exit codes: 0 success, 1 an error in the work itself (a rayprobe::error: unreadable or
// malformed input, a failed write), 2 a mistake on the command line (printed with the usage).

#include <exception>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <rayprobe/probe/error.hpp>

#include "commands.hpp"
#include "options.hpp"

namespace rayprobe::cli {

namespace {

const char* const program_synopsis =
    "rayprobe <command> [options]\n"
    "rayprobe <command> --help\n"
    "rayprobe --help";

/// A usage mistake of `command` (null: of the program), on standard error; exit code 2.
int usage_mistake(const CLI::App& program, const CLI::App* command, const std::string& message) {
  if (!command) {
    std::cerr << "rayprobe: " << message << '\n' << usage_of(program);
    return 2;
  }
  const std::string& name = command->get_name();
  std::cerr << "rayprobe " << name << ": " << message << '\n'
            << usage_of(*command) << "(see 'rayprobe " << name << " --help')\n";
  return 2;
}

int run(int argc, char** argv) {
  CLI::App program("rayprobe", "rayprobe");
  program.formatter(std::make_shared<help_formatter>(
      program_synopsis,
      "rayprobe measures ray shooting algorithms by the method of Havran & Purgathofer (2003)."));
  program.option_defaults()->group("options");
  program.set_help_flag("-h,--help", "show this help and exit");
  const std::vector<command> commands = {add_scene(program), add_run(program), add_measure(program),
                                         add_compare(program)};
  if (argc < 2) return usage_mistake(program, nullptr, "no command given");
  const std::string name = argv[1];
  if (name == "help") {
    std::cout << program.help();
    return 0;
  }
  if (name.empty() || name[0] != '-') {
    bool known = false;
    for (const command& c : commands) known = known || c.app->get_name() == name;
    if (!known) {
      std::cerr << "rayprobe: unknown command '" << name << "'\n" << program.help();
      return 2;
    }
  }
  program.require_subcommand(1);
  try {
    program.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << program.help();  // the help of the command given, if any
    return 0;
  } catch (const CLI::ParseError& e) {
    const auto given = program.get_subcommands();
    return usage_mistake(program, given.empty() ? nullptr : given.front(), e.what());
  }
  for (const command& c : commands) {
    if (!c.app->parsed()) continue;
    try {
      return c.run();
    } catch (const command_line_error& e) {
      return usage_mistake(program, c.app, e.message());
    }
  }
  return usage_mistake(program, nullptr, "no command given");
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
