#pragma once
/// \file benchmark/detail/label.hpp
/// The label a matrix benchmark carries beside its counters: what a counter (a double) cannot —
/// the scene and RSA, why a figure has no value, flags, estimators, spreads over the protocol's
/// repeats, the exact counts and the TP's events — so a `--benchmark_out` file converts back to
/// the same rows. Items are separated by " | "; inside an item '%', '|' and line breaks are
/// escaped as %25, %7C, %0A and %0D.
///
///   rayprobe 1 | scene tetra:2 | rsa bvh:ct=1,ci=1,leaf=4 | spec bvh:leaf=4 | undef rITM ...
///   | n/o NG the RSA does not expose ... | flag TR spread CV ... | est TR wall
///   | spread TR <min> <max> <cv> <repeats> | counts tests=12,steps=40 | event tir 3 | note ...

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace rayprobe::detail {

/// The first item of every matrix benchmark's label.
inline constexpr std::string_view label_magic = "rayprobe 1";
/// The separator of label items.
inline constexpr std::string_view label_separator = " | ";

/// Escapes '%', '|', '\n' and '\r' of one item's text.
inline std::string label_escape(std::string_view s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '%':
        o += "%25";
        break;
      case '|':
        o += "%7C";
        break;
      case '\n':
        o += "%0A";
        break;
      case '\r':
        o += "%0D";
        break;
      default:
        o += c;
    }
  }
  return o;
}

/// Undoes label_escape; false on a '%' not followed by one of the four codes.
inline bool label_unescape(std::string_view s, std::string& o) {
  o.clear();
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '%') {
      o += s[i];
      continue;
    }
    const std::string_view code = s.substr(i + 1, 2);
    if (code == "25")
      o += '%';
    else if (code == "7C")
      o += '|';
    else if (code == "0A")
      o += '\n';
    else if (code == "0D")
      o += '\r';
    else
      return false;
    i += 2;
  }
  return true;
}

/// Splits a label into its (still escaped) items.
inline std::vector<std::string_view> label_items(std::string_view label) {
  std::vector<std::string_view> items;
  std::size_t start = 0;
  for (;;) {
    const std::size_t p = label.find(label_separator, start);
    items.push_back(
        label.substr(start, p == std::string_view::npos ? std::string_view::npos : p - start));
    if (p == std::string_view::npos) break;
    start = p + label_separator.size();
  }
  return items;
}

/// Splits "word rest" at the first space; rest is empty when there is none.
inline void split_word(std::string_view s, std::string_view& word, std::string_view& rest) {
  const std::size_t p = s.find(' ');
  word = s.substr(0, p);
  rest = p == std::string_view::npos ? std::string_view{} : s.substr(p + 1);
}

}  // namespace rayprobe::detail
