#pragma once
/// \file tp/adversarial_table.hpp
/// The adversarial check's reports as a table: text, Markdown or CSV.

#include <sstream>
#include <string>
#include <vector>

#include "../method/text_table.hpp"
#include "adversarial_check.hpp"
#include "../method/number.hpp"

namespace rayprobe::tp {

/// The table of one or more reports: a row per scene and RSA (queries, agreements, ties,
/// invalid, disagreements, and the closest-hit / any-hit split of the last two), and with
/// `by_class` a row per class under each. Rendered by the toolkit's table renderer in `format`
/// ("text", "markdown", "csv").
inline std::string adversarial_table(const std::vector<adversarial_report>& reps, bool by_class,
                                     const std::string& format = "markdown") {
  rayprobe::text_table g;
  g.title = "Adversarial rays against naive";
  g.header = {"scene",   "RSA",      "class",    "queries",      "agree",   "ties",
              "invalid", "disagree", "ties c/a", "disagree c/a", "refused", "tol"};
  g.latex_header = g.header;
  g.csv_header = {"scene",
                  "rsa",
                  "class",
                  "queries",
                  "agreements",
                  "ties",
                  "invalid",
                  "disagreements",
                  "closest_ties",
                  "any_ties",
                  "closest_disagreements",
                  "any_disagreements",
                  "refused",
                  "tolerance"};
  g.left = {true, true, true, false, false, false, false, false, false, false, false, false};
  auto row = [&](const adversarial_report& rep, const adversarial_rsa_result& res,
                 const std::string& cls, const adversarial_tally& t) {
    const std::string tol = number::general(res.tolerance, 6);
    g.rows.push_back(
        {rep.scene, res.name, cls, std::to_string(t.queries), std::to_string(t.agreements),
         std::to_string(t.ties), std::to_string(t.invalid), std::to_string(t.disagreements),
         std::to_string(t.closest_ties) + "/" + std::to_string(t.any_ties),
         std::to_string(t.closest_disagreements) + "/" + std::to_string(t.any_disagreements),
         std::to_string(t.refused), tol});
    g.csv_rows.push_back({rep.scene, res.name, cls, std::to_string(t.queries),
                          std::to_string(t.agreements), std::to_string(t.ties),
                          std::to_string(t.invalid), std::to_string(t.disagreements),
                          std::to_string(t.closest_ties), std::to_string(t.any_ties),
                          std::to_string(t.closest_disagreements),
                          std::to_string(t.any_disagreements), std::to_string(t.refused), tol});
  };
  for (const adversarial_report& rep : reps)
    for (const adversarial_rsa_result& res : rep.rsas) {
      if (by_class && !g.rows.empty()) g.rule_before.push_back(g.rows.size());
      row(rep, res, "all", res.total);
      if (by_class)
        for (adversarial_class c : rep.classes)
          row(rep, res, name(c), res.by_class[static_cast<std::size_t>(c)]);
    }
  g.footnotes.push_back(
      "agree: same object as naive or both miss (closest), both occluded or neither (any-hit); "
      "ties: explained by the tolerance (equal distances within it, or naive's answer for the "
      "ray moved by it); invalid: NaN/Inf/zero-direction queries answered 'no hit' or rejected "
      "by every RSA; c/a: closest-hit / any-hit answers; refused: valid queries outside the RSA's "
      "range, not asked (counted as disagreements).");
  std::ostringstream out;
  if (format == "csv")
    rayprobe::render_csv(g, out);
  else if (format == "text")
    rayprobe::render_text(g, out);
  else
    rayprobe::render_markdown(g, out);
  return out.str();
}

}  // namespace rayprobe::tp
