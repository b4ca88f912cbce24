#include "result_json.hpp"

#include <fstream>

#include <nlohmann/json.hpp>

#include <rayprobe/probe/error.hpp>

namespace rayprobe::cli {

namespace {

figure read_figure(const nlohmann::json& row, const std::string& key) {
  if (!row.contains(key)) return figure::undefined("not in the file");
  const auto& v = row.at(key);
  figure f;
  if (v.is_number()) {
    f = figure::of(v.get<double>());
  } else {
    const std::string status = row.value(key + "_status", std::string("undefined"));
    const std::string reason = row.value(key + "_reason", std::string("no value in the file"));
    f = status == "not_observable" ? figure::not_observable(reason) : figure::undefined(reason);
  }
  if (row.contains(key + "_estimator"))
    f.with_estimator(row.at(key + "_estimator").get<std::string>());
  if (row.contains(key + "_spread")) {
    const auto& s = row.at(key + "_spread");
    f.with_spread(spread{s.value("min", 0.0), s.value("max", 0.0), s.value("cv", 0.0),
                         s.value("repeats", 0)});
    if (s.contains("samples")) f.with_samples(s.at("samples").get<std::vector<double>>());
  }
  if (row.contains(key + "_flag")) f.with_flag(row.at(key + "_flag").get<std::string>());
  return f;
}

}  // namespace

std::vector<minimum_test_output> read_result_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) RAYPROBE_THROW(io_error("rayprobe.cli", "cannot open " + path));
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    RAYPROBE_THROW(parse_error("rayprobe.cli", std::string("not valid JSON: ") + e.what(),
                               location::at_offset(path, e.byte)));
  }
  if (!doc.is_object() || !doc.contains("rows") || !doc.at("rows").is_array())
    RAYPROBE_THROW(parse_error(
        "rayprobe.cli", "expected an object with \"rows\" (the output of rayprobe run --json)",
        location{path}));
  std::vector<minimum_test_output> rows;
  std::size_t i = 0;
  for (const auto& r : doc.at("rows")) {
    if (!r.is_object() || !r.contains("scene") || !r.contains("rsa") ||
        !r.at("scene").is_string() || !r.at("rsa").is_string())
      RAYPROBE_THROW(parse_error("rayprobe.cli",
                                 "row " + std::to_string(i) + " has no \"scene\" and \"rsa\"",
                                 location{path}));
    minimum_test_output m;
    m.scene = r.at("scene").get<std::string>();
    m.rsa = r.at("rsa").get<std::string>();
    try {
      for (const auto& c : columns()) m.*(c.member) = read_figure(r, c.key);
    } catch (const nlohmann::json::exception& e) {
      RAYPROBE_THROW(parse_error("rayprobe.cli", "row " + std::to_string(i) + ": " + e.what(),
                                 location{path}));
    }
    rows.push_back(std::move(m));
    ++i;
  }
  return rows;
}

}  // namespace rayprobe::cli
