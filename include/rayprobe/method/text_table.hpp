#pragma once
/// \file method/text_table.hpp
/// A table of text cells rendered as aligned text, Markdown, CSV or LaTeX — the one function
/// behind every tabular report.

#include <cstddef>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace rayprobe {

/// Cells in rows under a header; `rule_before` rows get a horizontal rule above them.
struct text_table {
  std::string title;
  std::vector<std::pair<std::string, std::string>> settings;  ///< printed above the table
  std::vector<std::string> header;                            ///< plain-text / Markdown header
  std::vector<std::string> latex_header;                      ///< LaTeX header (same count)
  std::vector<std::string> csv_header;                        ///< CSV keys (same count)
  std::vector<bool> left;                          ///< left-aligned columns (others right-aligned)
  std::vector<std::vector<std::string>> rows;      ///< display text
  std::vector<std::vector<std::string>> csv_rows;  ///< CSV values (may be fewer rows)
  std::vector<std::size_t> rule_before;            ///< indices of rows preceded by a rule
  std::vector<std::string> footnotes;              ///< printed below the table
};

namespace detail {
/// Display width of UTF-8 text: code points, not counting combining marks (U+0300–U+036F).
inline std::size_t display_width(const std::string& s) {
  std::size_t w = 0;
  for (std::size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    std::size_t len = c < 0x80 ? 1 : c < 0xE0 ? 2 : c < 0xF0 ? 3 : 4;
    if (i + len > s.size()) len = s.size() - i;
    unsigned cp = c;
    if (len == 2) cp = ((c & 0x1Fu) << 6) | (static_cast<unsigned char>(s[i + 1]) & 0x3Fu);
    if (!(cp >= 0x300 && cp <= 0x36F)) ++w;
    i += len;
  }
  return w;
}
}  // namespace detail

namespace detail {
inline bool has_rule(const text_table& g, std::size_t row) {
  for (auto r : g.rule_before)
    if (r == row) return true;
  return false;
}
}  // namespace detail

inline void render_text(const text_table& g, std::ostream& out) {
  if (!g.title.empty()) out << g.title << "\n";
  for (const auto& [k, v] : g.settings) out << "  " << k << ": " << v << "\n";
  std::vector<std::size_t> w(g.header.size(), 0);
  for (std::size_t c = 0; c < g.header.size(); ++c) w[c] = detail::display_width(g.header[c]);
  for (const auto& r : g.rows)
    for (std::size_t c = 0; c < r.size() && c < w.size(); ++c)
      w[c] = std::max(w[c], detail::display_width(r[c]));
  auto line = [&](const std::vector<std::string>& cells) {
    std::string s;
    for (std::size_t c = 0; c < w.size(); ++c) {
      const std::string& t = c < cells.size() ? cells[c] : std::string();
      const std::string pad(w[c] - std::min(w[c], detail::display_width(t)), ' ');
      if (c) s += "  ";
      s += g.left[c] ? t + pad : pad + t;
    }
    while (!s.empty() && s.back() == ' ') s.pop_back();
    out << s << "\n";
  };
  std::size_t total = 0;
  for (auto x : w) total += x;
  total += w.empty() ? 0 : 2 * (w.size() - 1);
  const std::string rule(total, '-');
  line(g.header);
  out << rule << "\n";
  for (std::size_t i = 0; i < g.rows.size(); ++i) {
    if (detail::has_rule(g, i)) out << rule << "\n";
    line(g.rows[i]);
  }
  for (const auto& f : g.footnotes) out << f << "\n";
}

namespace detail {
inline std::string markdown_escape(const std::string& s) {
  std::string r;
  for (char c : s) {
    if (c == '|') r += '\\';
    r += c;
  }
  return r;
}
}  // namespace detail

inline void render_markdown(const text_table& g, std::ostream& out) {
  if (!g.title.empty()) out << "**" << detail::markdown_escape(g.title) << "**\n\n";
  for (const auto& [k, v] : g.settings)
    out << "- " << detail::markdown_escape(k) << ": " << detail::markdown_escape(v) << "\n";
  if (!g.settings.empty()) out << "\n";
  out << "|";
  for (const auto& h : g.header) out << " " << detail::markdown_escape(h) << " |";
  out << "\n|";
  for (std::size_t c = 0; c < g.header.size(); ++c) out << (g.left[c] ? ":---|" : "---:|");
  out << "\n";
  for (const auto& r : g.rows) {
    out << "|";
    for (const auto& cell : r) out << " " << detail::markdown_escape(cell) << " |";
    out << "\n";
  }
  if (!g.footnotes.empty()) out << "\n";
  for (const auto& f : g.footnotes) out << detail::markdown_escape(f) << "\n\n";
}

namespace detail {
inline std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string r = "\"";
  for (char c : s) {
    if (c == '"') r += '"';
    r += c;
  }
  return r + "\"";
}
}  // namespace detail

inline void render_csv(const text_table& g, std::ostream& out) {
  for (std::size_t c = 0; c < g.csv_header.size(); ++c)
    out << (c ? "," : "") << detail::csv_field(g.csv_header[c]);
  out << "\n";
  for (const auto& r : g.csv_rows) {
    for (std::size_t c = 0; c < r.size(); ++c) out << (c ? "," : "") << detail::csv_field(r[c]);
    out << "\n";
  }
}

namespace detail {
inline std::string latex_escape(const std::string& s) {
  std::string r;
  for (char c : s) {
    switch (c) {
      case '_':
      case '%':
      case '&':
      case '#':
      case '$':
      case '{':
      case '}':
        r += '\\';
        r += c;
        break;
      case '\\':
        r += "\\textbackslash{}";
        break;
      case '~':
        r += "\\textasciitilde{}";
        break;
      case '^':
        r += "\\textasciicircum{}";
        break;
      default:
        r += c;
    }
  }
  return r;
}
}  // namespace detail

/// LaTeX tabular; cells are escaped, headers are taken as LaTeX already.
inline void render_latex(const text_table& g, std::ostream& out) {
  if (!g.title.empty()) out << "% " << g.title << "\n";
  for (const auto& [k, v] : g.settings) out << "% " << k << ": " << v << "\n";
  out << "\\begin{tabular}{";
  for (std::size_t c = 0; c < g.header.size(); ++c) out << (g.left[c] ? 'l' : 'r');
  out << "}\n\\hline\n";
  for (std::size_t c = 0; c < g.latex_header.size(); ++c)
    out << (c ? " & " : "") << g.latex_header[c];
  out << " \\\\\n\\hline\n";
  for (std::size_t i = 0; i < g.rows.size(); ++i) {
    if (detail::has_rule(g, i)) out << "\\hline\n";
    for (std::size_t c = 0; c < g.rows[i].size(); ++c)
      out << (c ? " & " : "") << detail::latex_escape(g.rows[i][c]);
    out << " \\\\\n";
  }
  out << "\\hline\n\\end{tabular}\n";
  for (const auto& f : g.footnotes) out << "% " << f << "\n";
}

}  // namespace rayprobe
