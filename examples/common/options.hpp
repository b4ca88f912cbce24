#pragma once
// The command line of rayprobe's example and benchmark programs, read with CLI11: parse() prints
// the help (exit 0) or a usage error naming the option (exit 2), and the options several
// programs share are declared once here (their SPD and RSA forms in spd_options.hpp).

#include <CLI/CLI.hpp>

#include <rayprobe/method/report.hpp>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace rayprobe::options {

/// The exit status of a mistake on the command line.
constexpr int usage_status = 2;

/// The usage line of `app` ("Usage: program [OPTIONS] ...").
inline std::string usage_line(const CLI::App& app) {
  return CLI::Formatter().make_usage(&app, app.get_name());
}

/// Prints a usage error of `app` on standard error — the program, the message (which names the
/// option), the usage line — and exits with usage_status.
[[noreturn]] inline void usage_error(const CLI::App& app, const std::string& message) {
  std::fprintf(stderr, "%s: %s\n%sRun with --help for more information.\n", app.get_name().c_str(),
               message.c_str(), usage_line(app).c_str());
  std::exit(usage_status);
}

/// Reads argv into `app`'s options. --help prints the help on standard output and exits 0; a
/// mistake (an unknown option, a missing or malformed value, a value out of range or not among
/// the choices) is a usage_error.
inline void parse(CLI::App& app, int argc, const char* const* argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    std::exit(0);
  } catch (const CLI::CallForAllHelp&) {
    std::fputs(app.help("", CLI::AppFormatMode::All).c_str(), stdout);
    std::exit(0);
  } catch (const CLI::ParseError& e) {
    usage_error(app, e.what());
  }
}

/// --resolution: pixels across the image, a whole number in lo..hi.
inline CLI::Option* add_resolution(CLI::App& app, int& pixels, const std::string& help, int lo = 1,
                                   int hi = 16384, const std::string& name = "--resolution") {
  return app.add_option(name, pixels, help)->check(CLI::Range(lo, hi))->capture_default_str();
}

/// --repeats: how many times each measurement is taken, a whole number in lo..hi.
inline CLI::Option* add_repeats(CLI::App& app, int& repeats, const std::string& help, int lo = 1,
                                int hi = 100, const std::string& name = "--repeats") {
  return app.add_option(name, repeats, help)->check(CLI::Range(lo, hi))->capture_default_str();
}

/// --threads: worker threads, a whole number in lo..hi (0 where the program reads it as "the
/// hardware's count").
inline CLI::Option* add_threads(CLI::App& app, unsigned& threads, const std::string& help,
                                unsigned lo = 0, unsigned hi = 256) {
  return app.add_option("--threads", threads, help)->check(CLI::Range(lo, hi));
}

/// --format: how the table of results is printed (text, markdown, csv, json or latex; txt, md
/// and tex as well).
inline CLI::Option* add_format(CLI::App& app, output_format& format,
                               const std::string& help = "how the results are printed") {
  return app
      .add_option_function<std::string>(
          "--format", [&format](const std::string& name) { format = parse_output_format(name); },
          help)
      ->check(CLI::IsMember({"text", "markdown", "csv", "json", "latex", "txt", "md", "tex"}))
      ->type_name("FORMAT")
      ->default_str("text");
}

}  // namespace rayprobe::options
