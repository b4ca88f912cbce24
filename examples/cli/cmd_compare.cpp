// `rayprobe compare A.json B.json`: the comparison of two RSAs by docs/method.md §7, scene by scene,
// from the JSON files of two `rayprobe run --json` runs (or one file holding both RSAs).

#include <iostream>
#include <set>
#include <string>
#include <vector>

#include <rayprobe/method/compare.hpp>

#include "args.hpp"
#include "commands.hpp"
#include "result_json.hpp"

namespace rayprobe::cli {

namespace {
std::vector<minimum_test_output> pick(const std::vector<minimum_test_output>& rows, const std::string& rsa,
                                      const std::string& file, const std::string& opt, const std::string& usage) {
  std::set<std::string> names;
  for (const auto& r : rows) names.insert(r.rsa);
  std::string chosen = rsa;
  if (chosen.empty()) {
    if (names.size() != 1) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      throw command_line_error(file + " holds " + std::to_string(names.size()) + " RSAs (" + list + "); choose one with " + opt, usage);
    }
    chosen = *names.begin();
  }
  std::vector<minimum_test_output> out;
  for (const auto& r : rows)
    if (r.rsa == chosen || r.rsa.rfind(chosen + ":", 0) == 0) out.push_back(r);
  if (out.empty()) throw command_line_error(file + " has no rows of RSA '" + chosen + "'", usage);
  return out;
}
}  // namespace

int run_compare(const std::vector<std::string>& argv) {
  std::string a_file, b_file, a_rsa, b_rsa, format = "text";
  arg_parser args("rayprobe compare A.json B.json [--a RSA] [--b RSA] [--format FMT]",
                  "Compares RSA A with RSA B on every scene both files have (docs/method.md §7): memory\n"
                  "(NG + NE), use of hierarchy and empty space, build, speed (TR - TAPP, YRUN), where the\n"
                  "time goes (YRAT, YRUN*YRAT, YRUN*(1-YRAT)) and structural efficiency (rITM, N̄TS,\n"
                  "N̄EETS/N̄ETS), with the ratio A/B. A and B may be the same file holding both RSAs.");
  args.positional("A.json", "rows of RSA A (rayprobe run --json)", &a_file)
      .positional("B.json", "rows of RSA B", &b_file)
      .option("a", 0, "RSA", "the RSA of A.json to compare (needed when it holds several)", &a_rsa)
      .option("b", 0, "RSA", "the RSA of B.json to compare", &b_rsa)
      .option("format", 'f', "FMT", "text, markdown, csv, json or latex (default text)", &format);
  if (!args.parse(argv)) {
    std::cout << args.help();
    return 0;
  }
  if (!args.seen("A.json") || !args.seen("B.json")) throw command_line_error("two JSON files needed", args.usage());
  output_format fmt;
  try {
    fmt = parse_output_format(format);
  } catch (const usage_error& e) {
    throw command_line_error(e.message(), args.usage());
  }
  const auto a = pick(read_result_json(a_file), a_rsa, a_file, "--a", args.usage());
  const auto b = pick(read_result_json(b_file), b_rsa, b_file, "--b", args.usage());
  std::vector<comparison> cs;
  for (const auto& ra : a)
    for (const auto& rb : b)
      if (ra.scene == rb.scene) cs.push_back(compare(ra, rb));
  if (cs.empty()) throw command_line_error("the two files have no scene in common", args.usage());
  render(std::cout, cs, fmt);
  return 0;
}

}  // namespace rayprobe::cli
