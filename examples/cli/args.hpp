#pragma once
/// \file examples/cli/args.hpp
/// The command-line parser every rayprobe subcommand uses: long options (`--size 4`,
/// `--size=4`), short options (`-o FILE`, `-oFILE`), flags, positionals, `--` to end the options,
/// and `--help`/`-h` on every command. Mistakes throw command_line_error, which the program prints
/// with the command's usage and exit code 2.

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <rayprobe/probe/error.hpp>

namespace rayprobe::cli {

/// A mistake on the command line (unknown command or option, missing or malformed value).
class command_line_error : public error {
 public:
  /// `usage` is the synopsis of the command concerned, printed after the message.
  explicit command_line_error(const std::string& message, std::string usage = {})
      : error("rayprobe.cli", message), usage_(std::move(usage)) {}
  /// The usage lines of the command concerned (may be empty).
  const std::string& usage() const noexcept { return usage_; }

 private:
  std::string usage_;
};

/// Parses the arguments of one command into variables the command owns.
class arg_parser {
 public:
  /// `usage` is the synopsis (one or more lines, without "usage: "), `description` one paragraph.
  arg_parser(std::string usage, std::string description);

  /// A boolean option: present sets *out to true.
  arg_parser& flag(const std::string& long_name, char short_name, const std::string& help,
                   bool* out);
  /// An option with a text value.
  arg_parser& option(const std::string& long_name, char short_name, const std::string& metavar,
                     const std::string& help, std::string* out);
  /// An option with an integer value (decimal; an error if not a whole number in range).
  arg_parser& option(const std::string& long_name, char short_name, const std::string& metavar,
                     const std::string& help, int* out);
  /// An option with a finite real value.
  arg_parser& option(const std::string& long_name, char short_name, const std::string& metavar,
                     const std::string& help, double* out);
  /// The next positional argument; positionals are taken in the order declared.
  arg_parser& positional(const std::string& name, const std::string& help, std::string* out);

  /// Parses `args` (the arguments after the command name). Returns false when --help was given:
  /// the caller prints help() and exits 0. Throws command_line_error, carrying usage(), on a
  /// mistake.
  bool parse(const std::vector<std::string>& args);

  /// True when the option (long name, without dashes) or positional appeared.
  bool seen(const std::string& name) const;

  /// "usage: …" lines.
  std::string usage() const;
  /// Usage, description and the list of options.
  std::string help() const;

 private:
  struct spec {
    std::string long_name;
    char short_name = 0;
    std::string metavar;  // empty for a flag
    std::string help;
    std::function<void(const std::string& value, const std::string& shown)> set;
    bool seen = false;
  };
  bool parse_unchecked(const std::vector<std::string>& args);
  spec* find_long(const std::string& name);
  spec* find_short(char c);

  std::string usage_;
  std::string description_;
  std::vector<spec> options_;
  std::vector<spec> positionals_;
};

/// Parses a whole decimal integer; `what` names the option in the error.
int parse_int(const std::string& text, const std::string& what);
/// Parses a finite real number; `what` names the option in the error.
double parse_double(const std::string& text, const std::string& what);

}  // namespace rayprobe::cli
