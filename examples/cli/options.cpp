#include "options.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

#include "atomic_output.hpp"

namespace rayprobe::cli {

help_formatter::help_formatter(std::string synopsis, std::string description)
    : synopsis_(std::move(synopsis)), description_(std::move(description)) {
  column_width(26);
  label("Positionals", "arguments");
  label("Subcommands", "commands");
}

std::string help_formatter::make_usage(const CLI::App*, std::string) const {
  std::ostringstream os;
  std::istringstream lines(synopsis_);
  std::string line;
  bool first = true;
  while (std::getline(lines, line)) {
    os << (first ? "usage: " : "       ") << line << '\n';
    first = false;
  }
  return os.str();
}

std::string help_formatter::make_help(const CLI::App* app, std::string name,
                                      CLI::AppFormatMode mode) const {
  if (mode == CLI::AppFormatMode::Sub) return CLI::Formatter::make_help(app, name, mode);
  std::ostringstream out;
  out << make_usage(app, name) << '\n' << description_ << '\n';
  out << make_positionals(app) << make_groups(app, mode) << make_subcommands(app, mode);
  return out.str();
}

std::string help_formatter::make_option(const CLI::Option* opt, bool is_positional) const {
  std::string left;
  if (is_positional) {
    left = opt->get_name();
  } else {
    const auto& shorts = opt->get_snames();
    left = shorts.empty() ? "    " : "-" + shorts.front() + ", ";
    left += "--" + opt->get_lnames().front();
    if (opt->get_type_size() != 0) {
      std::string metavar = opt->get_type_name();
      metavar = metavar.substr(0, metavar.find(':'));  // without the validators' descriptions
      left += " " + metavar;
    }
  }
  std::string row = "  " + left;
  const std::size_t w = get_column_width();
  row += left.size() < w - 2 ? std::string(w - 2 - left.size(), ' ')
                             : "\n  " + std::string(w - 2, ' ');
  return row + opt->get_description() + '\n';
}

CLI::App* add_command(CLI::App& app, const std::string& name, const std::string& summary,
                      const std::string& synopsis, const std::string& description) {
  CLI::App* c = app.add_subcommand(name, summary);
  c->formatter(std::make_shared<help_formatter>(synopsis, description));
  c->group("commands");
  c->option_defaults()->group("options");
  // An option given twice takes its last value (a script may append an override).
  c->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  c->set_help_flag("-h,--help", "show this help and exit");
  return c;
}

std::string usage_of(const CLI::App& command) {
  const auto f = std::dynamic_pointer_cast<CLI::Formatter>(command.get_formatter());
  return f ? f->make_usage(&command, command.get_name()) : "usage: " + command.get_name() + "\n";
}

const CLI::Validator positive(
    [](std::string& s) -> std::string {
      double v = 0;
      std::istringstream in(s);
      if (!(in >> v) || !in.eof() || !std::isfinite(v)) return "'" + s + "' is not a number";
      return v > 0 ? std::string() : "must be positive, not " + s;
    },
    "POSITIVE");

cpu_choice parse_cpu_choice(const std::string& text) {
  cpu_choice c;
  if (text == "start") return c;
  if (text == "none") {
    c.how = cpu_choice::kind::none;
    return c;
  }
  int v = -1;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || v < 0 || v > 4095)
    RAYPROBE_THROW(
        usage_error("rayprobe.cli", "must be start, none or a CPU number, not '" + text + "'"));
  c.how = cpu_choice::kind::number;
  c.number = v;
  return c;
}

void add_repeat_options(CLI::App& app, repeat_options& o) {
  app.add_option(
         "-k,--repeats", o.repeats,
         "timed runs and replays per experiment (default " + std::to_string(o.repeats) + ")")
      ->type_name("K")
      ->check(CLI::Range(1, 1000));
  app.add_option("--warmup", o.warmup,
                 "timed runs and replays before the repeats, discarded (default " +
                     std::to_string(o.warmup) +
                     ": the first runs' one-off costs); run: with 1 or more, a build before the "
                     "timed one too")
      ->type_name("W")
      ->check(CLI::Range(0, 100));
  app.add_option("--max-cv", o.max_cv,
                 "flag time figures whose spread over repeats exceeds CV (default 0.05)")
      ->type_name("CV")
      ->check(positive);
  add_choice(app, "--summary", o.summary, parse_repeat_summary, repeat_summary_names(), "S",
             "each time figure's value: the median of its repeats (default) or the fastest repeat");
}

void add_output_options(CLI::App& app, output_options& o, const std::string& rows) {
  app.add_option("--json", o.json, "write " + rows + " as JSON")->type_name("FILE");
  app.add_option("--csv", o.csv, "write " + rows + " as CSV")->type_name("FILE");
  app.add_option("--markdown", o.markdown, "write the tables as Markdown")->type_name("FILE");
  app.add_option("--latex", o.latex, "write the tables as LaTeX")->type_name("FILE");
  add_choice(
      app, "-f,--format", o.format, [](const std::string& s) { return parse_output_format(s); },
      {"text", "txt", "markdown", "md", "csv", "json", "latex", "tex"}, "FMT",
      "format of the tables on standard output: text (default), markdown, csv, json or latex");
}

void add_cpu_option(CLI::App& app, cpu_choice& c, const std::string& help) {
  add_parsed(app, "--cpu", c, parse_cpu_choice, "C", help);
}

void write_outputs(const output_options& o,
                   const std::function<void(std::ostream&, output_format)>& render_to) {
  for (const auto& [path, f] : {std::pair<std::string, output_format>{o.json, output_format::json},
                                {o.csv, output_format::csv},
                                {o.markdown, output_format::markdown},
                                {o.latex, output_format::latex}}) {
    if (path.empty()) continue;
    atomic_output out(path);
    render_to(out.stream(), f);
    out.commit();
  }
}

}  // namespace rayprobe::cli
