// `rayprobe compare A.json B.json`: the comparison of two RSAs by docs/method.md §7, scene by
// scene, from the JSON files of two `rayprobe run --json` runs (or one file holding both RSAs).

#include <iostream>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <rayprobe/method/compare.hpp>

#include "commands.hpp"
#include "options.hpp"
#include "result_json.hpp"

namespace rayprobe::cli {

namespace {
std::vector<minimum_test_output> pick(const std::vector<minimum_test_output>& rows,
                                      const std::string& rsa, const std::string& file,
                                      const std::string& opt) {
  std::set<std::string> names;
  for (const auto& r : rows) names.insert(r.rsa);
  std::string chosen = rsa;
  if (chosen.empty()) {
    if (names.size() != 1) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      throw command_line_error(file + " holds " + std::to_string(names.size()) + " RSAs (" + list +
                               "); choose one with " + opt);
    }
    chosen = *names.begin();
  }
  std::vector<minimum_test_output> out;
  for (const auto& r : rows)
    if (r.rsa == chosen || r.rsa.rfind(chosen + ":", 0) == 0) out.push_back(r);
  if (out.empty()) throw command_line_error(file + " has no rows of RSA '" + chosen + "'");
  return out;
}

/// The options of `rayprobe compare`.
struct compare_options {
  std::string a_file, b_file, a_rsa, b_rsa;
  output_format format = output_format::text;
};

int run_compare(const compare_options& o) {
  if (o.a_file.empty() || o.b_file.empty()) throw command_line_error("two JSON files needed");
  const auto a = pick(read_result_json(o.a_file), o.a_rsa, o.a_file, "--a");
  const auto b = pick(read_result_json(o.b_file), o.b_rsa, o.b_file, "--b");
  std::vector<comparison> cs;
  for (const auto& ra : a)
    for (const auto& rb : b)
      if (ra.scene == rb.scene) cs.push_back(compare(ra, rb));
  if (cs.empty()) throw command_line_error("the two files have no scene in common");
  render(std::cout, cs, o.format);
  return 0;
}

}  // namespace

command add_compare(CLI::App& program) {
  auto o = std::make_shared<compare_options>();
  CLI::App* c = add_command(
      program, "compare", "compare two RSAs from two `run --json` files (docs/method.md §7)",
      "rayprobe compare A.json B.json [--a RSA] [--b RSA] [--format FMT]",
      "Compares RSA A with RSA B on every scene both files have (docs/method.md §7): memory\n"
      "(NG + NE), use of hierarchy and empty space, build, speed (TR - TAPP, YRUN), where the\n"
      "time goes (YRAT, YRUN*YRAT, YRUN*(1-YRAT)) and structural efficiency (rITM, N̄TS,\n"
      "N̄EETS/N̄ETS), with the ratio A/B. A and B may be the same file holding both RSAs.");
  c->add_option("A.json", o->a_file, "rows of RSA A (rayprobe run --json)");
  c->add_option("B.json", o->b_file, "rows of RSA B");
  c->add_option("--a", o->a_rsa, "the RSA of A.json to compare (needed when it holds several)")
      ->type_name("RSA");
  c->add_option("--b", o->b_rsa, "the RSA of B.json to compare")->type_name("RSA");
  add_choice(
      *c, "-f,--format", o->format, [](const std::string& s) { return parse_output_format(s); },
      {"text", "txt", "markdown", "md", "csv", "json", "latex", "tex"}, "FMT",
      "text, markdown, csv, json or latex (default text)");
  return {c, [o] { return run_compare(*o); }};
}

}  // namespace rayprobe::cli
