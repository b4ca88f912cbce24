#pragma once
/// \file examples/cli/options.hpp
/// The command line of the rayprobe program, on CLI11: the error a command throws for a usage
/// mistake, the help's layout (each command's synopsis, its description, its options with their
/// metavariables), options whose text a library parser turns into a type once, where it arrives,
/// and the option shapes `rayprobe run` and `rayprobe measure` share.

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include <rayprobe/method/report.hpp>
#include <rayprobe/method/settings.hpp>
#include <rayprobe/probe/error.hpp>

namespace rayprobe::cli {

/// A mistake on the command line that only the command sees (a missing operand, options that
/// exclude each other): printed with the command's usage, exit code 2.
class command_line_error : public error {
 public:
  explicit command_line_error(const std::string& message) : error("rayprobe.cli", message) {}
};

/// The help of a command: "usage: " and its synopsis lines, the description, then the
/// arguments and options, each with its metavariable and explanation.
class help_formatter : public CLI::Formatter {
 public:
  /// `synopsis`: one or more lines, without "usage: "; `description`: the paragraphs after it
  /// (the command's one-line summary, its CLI11 description, is what the list of commands shows).
  help_formatter(std::string synopsis, std::string description);
  std::string make_usage(const CLI::App* app, std::string name) const override;
  std::string make_help(const CLI::App* app, std::string name,
                        CLI::AppFormatMode mode) const override;
  std::string make_option(const CLI::Option* opt, bool is_positional) const override;

 private:
  std::string synopsis_, description_;
};

/// A subcommand of `app` with its synopsis (for the usage lines) and its description.
CLI::App* add_command(CLI::App& app, const std::string& name, const std::string& summary,
                      const std::string& synopsis, const std::string& description);

/// The "usage: …" lines of a command.
std::string usage_of(const CLI::App& command);

/// An option whose text `parse` turns into `out` (a library parser: it throws usage_error on a
/// mistake, reported as the option's error), after the text is checked to be one of `choices`
/// (CLI::IsMember), where given. `metavar` is shown in the help.
template <class T, class Parse>
CLI::Option* add_parsed(CLI::App& app, const std::string& names, T& out, Parse parse,
                        const std::string& metavar, const std::string& help,
                        const std::vector<std::string>& choices = {}) {
  CLI::Option* opt = app.add_option_function<std::string>(
      names, [](const std::string&) {}, help);
  if (!choices.empty()) opt->check(CLI::IsMember(choices));
  opt->each([&out, parse](const std::string& text) {
    try {
      out = parse(text);
    } catch (const rayprobe::error& e) {
      throw CLI::ValidationError(e.message(),
                                 CLI::ExitCodes::ValidationError);  // CLI11 adds the option's name
    }
  });
  opt->type_name(metavar);
  return opt;
}

/// An enumerated choice: the text must be one of `choices`, then `parse` gives the value.
template <class T, class Parse>
CLI::Option* add_choice(CLI::App& app, const std::string& names, T& out, Parse parse,
                        const std::vector<std::string>& choices, const std::string& metavar,
                        const std::string& help) {
  return add_parsed(app, names, out, parse, metavar, help, choices);
}

/// A real number > 0.
extern const CLI::Validator positive;

/// The CPU every run goes on (--cpu): the one the program starts on, none (not pinned), or a
/// number.
struct cpu_choice {
  enum class kind { start, none, number } how = kind::start;
  int number = -1;
};
/// Parses "start", "none" or a CPU number 0..4095 (usage_error otherwise).
cpu_choice parse_cpu_choice(const std::string& text);

/// The repeats of the protocol, shared by `run` and `measure`.
struct repeat_options {
  int repeats = 5;
  int warmup = 1;
  double max_cv = 0.05;
  repeat_summary summary = repeat_summary::median;
};
/// --repeats/-k, --warmup, --max-cv and --summary (their defaults from `o`).
void add_repeat_options(CLI::App& app, repeat_options& o);

/// What `run` and `measure` print and write.
struct output_options {
  output_format format = output_format::text;
  std::string json, csv, markdown, latex;
};
/// --format/-f and --json, --csv, --markdown, --latex; `rows` names what the files hold ("every
/// row", "the row").
void add_output_options(CLI::App& app, output_options& o, const std::string& rows);

/// --cpu C with the help text `help`.
void add_cpu_option(CLI::App& app, cpu_choice& c, const std::string& help);

/// Writes the tables of `o` that are asked for (files), each rendered by `render_to(stream,
/// format)`.
void write_outputs(const output_options& o,
                   const std::function<void(std::ostream&, output_format)>& render_to);

}  // namespace rayprobe::cli
