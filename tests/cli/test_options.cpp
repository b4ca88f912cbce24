// The command line's options (examples/cli/options.cpp): typed options and choices parsed once
// into the library's types, the option shapes `run` and `measure` share, and the help's layout.

#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include <rayprobe/tp/settings.hpp>

#include "options.hpp"

using Catch::Matchers::Contains;
namespace cli = rayprobe::cli;

namespace {

struct fixture {
  CLI::App program{"test program", "test"};
  CLI::App* cmd = nullptr;
  cli::repeat_options repeats;
  cli::output_options out;
  cli::cpu_choice cpu;
  rayprobe::tp::run_order order = rayprobe::tp::run_order::turns;
  rayprobe::tp::spd_tmin_estimator estimator;
  std::string name;
  fixture() {
    cmd =
        cli::add_command(program, "go", "one line", "test go NAME [--order O]", "A test command.");
    cmd->add_option("NAME", name, "the name");
    cli::add_repeat_options(*cmd, repeats);
    cli::add_output_options(*cmd, out, "every row");
    cli::add_cpu_option(*cmd, cpu, "the CPU");
    cli::add_choice(*cmd, "--order", order, rayprobe::tp::parse_run_order,
                    rayprobe::tp::run_order_names(), "O", "the order");
    cli::add_parsed(*cmd, "-e,--estimator", estimator, rayprobe::tp::parse_spd_tmin_estimator, "E",
                    "the estimator");
  }
  void parse(std::vector<std::string> args) {
    args.insert(args.begin(), "go");
    std::reverse(args.begin(), args.end());  // CLI11 takes a reversed vector
    program.parse(args);
  }
  // The error CLI11 reports for `args`, or "no error".
  std::string error_of(std::vector<std::string> args) {
    try {
      parse(std::move(args));
    } catch (const CLI::ParseError& e) {
      return e.what();
    }
    return "no error";
  }
};

}  // namespace

TEST_CASE("options: typed values and choices become the library's types") {
  fixture f;
  f.parse({"tetra", "-k", "7", "--warmup=0", "--summary", "fastest", "--max-cv", "0.1", "-f", "md",
           "--json", "x.json", "--cpu", "3", "--order", "sequence", "-esampled:4"});
  CHECK(f.name == "tetra");
  CHECK(f.repeats.repeats == 7);
  CHECK(f.repeats.warmup == 0);
  CHECK(f.repeats.summary == rayprobe::repeat_summary::fastest);
  CHECK(f.repeats.max_cv == 0.1);
  CHECK(f.out.format == rayprobe::output_format::markdown);
  CHECK(f.out.json == "x.json");
  CHECK(f.cpu.how == cli::cpu_choice::kind::number);
  CHECK(f.cpu.number == 3);
  CHECK(f.order == rayprobe::tp::run_order::sequence);
  CHECK(f.estimator.how == rayprobe::tp::spd_tmin_estimator::kind::sampled);
  CHECK(f.estimator.every == 4);
  CHECK(name(f.estimator) == "sampled:4");

  fixture h;  // an option given twice takes its last value
  h.parse({"-k", "2", "--order", "sequence", "-k", "3", "--order", "turns"});
  CHECK(h.repeats.repeats == 3);
  CHECK(h.order == rayprobe::tp::run_order::turns);

  fixture g;  // the defaults stay where nothing is given
  g.parse({});
  CHECK(g.repeats.repeats == 5);
  CHECK(g.repeats.summary == rayprobe::repeat_summary::median);
  CHECK(g.cpu.how == cli::cpu_choice::kind::start);
  CHECK(name(g.estimator) == "batch");
}

TEST_CASE("options: every mistake names its option") {
  CHECK_THAT(fixture().error_of({"--bogus"}), Contains("--bogus"));
  CHECK_THAT(fixture().error_of({"--repeats"}), Contains("--repeats") && Contains("missing"));
  CHECK_THAT(fixture().error_of({"--repeats", "0"}),
             Contains("--repeats") && Contains("not in range 1 to 1000"));
  CHECK_THAT(fixture().error_of({"--repeats", "four"}), Contains("--repeats") && Contains("four"));
  CHECK_THAT(fixture().error_of({"--max-cv", "0"}), Contains("--max-cv: must be positive"));
  CHECK_THAT(fixture().error_of({"--max-cv", "x"}),
             Contains("--max-cv") && Contains("not a number"));
  CHECK_THAT(fixture().error_of({"--summary", "mean"}),
             Contains("--summary: mean not in {median,fastest}"));
  CHECK_THAT(fixture().error_of({"--order", "random"}),
             Contains("--order: random not in {turns,sequence}"));
  CHECK_THAT(fixture().error_of({"--format", "xml"}), Contains("--format") && Contains("xml"));
  CHECK_THAT(fixture().error_of({"--cpu", "fast"}),
             Contains("--cpu: must be start, none or a CPU number"));
  CHECK_THAT(fixture().error_of({"--estimator", "guess"}),
             Contains("--estimator: unknown estimator 'guess'"));
  CHECK_THAT(fixture().error_of({"--estimator", "sampled:0"}),
             Contains("--estimator") && Contains("sampling period"));
}

TEST_CASE(
    "options: the help shows the synopsis, the description and every option with its "
    "metavariable") {
  fixture f;
  const std::string help = f.cmd->help();
  CHECK_THAT(help, Contains("usage: test go NAME [--order O]\n\nA test command.\n"));
  CHECK_THAT(help, Contains("-k, --repeats K") &&
                       Contains("timed runs and replays per experiment (default 5)"));
  CHECK_THAT(help, Contains("    --warmup W") && Contains("    --max-cv CV") &&
                       Contains("    --summary S"));
  CHECK_THAT(help, Contains("-f, --format FMT") && Contains("    --json FILE") &&
                       Contains("write every row as JSON"));
  CHECK_THAT(help,
             Contains("    --cpu C") && Contains("    --order O") && Contains("-e, --estimator E"));
  CHECK_THAT(help, Contains("-h, --help") && Contains("arguments:\n  NAME"));
  CHECK(cli::usage_of(*f.cmd) == "usage: test go NAME [--order O]\n");
}

TEST_CASE("options: the library's parsers and names agree") {
  for (const std::string& n : rayprobe::tp::run_order_names())
    CHECK(name(rayprobe::tp::parse_run_order(n)) == n);
  for (const std::string& n : rayprobe::tp::ideal_mode_names())
    CHECK(name(rayprobe::tp::parse_ideal_mode(n)) == n);
  for (const std::string& n : rayprobe::tp::run_clock_names())
    CHECK(name(rayprobe::tp::parse_run_clock(n)) == n);
  for (const std::string& n : rayprobe::repeat_summary_names())
    CHECK(name(rayprobe::parse_repeat_summary(n)) == n);
  for (const std::string& n : rayprobe::t_it_estimator_names())
    CHECK(name(rayprobe::parse_t_it_estimator(n)) == n);
  for (const std::string& n : rayprobe::tmin_estimator_names())
    CHECK(name(rayprobe::parse_tmin_estimator(n)) == n);
  for (const char* n : {"batch", "per-call", "sampled:16", "difference"})
    CHECK(name(rayprobe::tp::parse_spd_tmin_estimator(n)) == n);
  CHECK_THROWS_AS(rayprobe::tp::parse_run_order("random"), rayprobe::usage_error);
  CHECK_THROWS_WITH(rayprobe::parse_repeat_summary("mean"),
                    Contains("unknown summary 'mean' (expected median or fastest)"));
  CHECK_THROWS_AS(cli::parse_cpu_choice("-1"), rayprobe::usage_error);
  CHECK(cli::parse_cpu_choice("none").how == cli::cpu_choice::kind::none);
}
