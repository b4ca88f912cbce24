#pragma once
/// \file benchmark/detail/json_reader.hpp
/// A small JSON reader for Google Benchmark's `--benchmark_out` files (the core layer has no JSON
/// library). It accepts RFC 8259 JSON plus the NaN, Infinity and -Infinity tokens Google Benchmark
/// writes for such counters, keeps each value's line and column, and throws parse_error naming the
/// place and what was expected.

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "../../probe/error.hpp"

namespace rayprobe::detail {

/// One parsed JSON value with the place it started.
struct json_value {
  enum class kind : unsigned char { null, boolean, number, string, array, object };
  kind type = kind::null;
  bool boolean = false;
  double number = 0;
  std::string string;
  std::vector<json_value> items;                            ///< array elements
  std::vector<std::pair<std::string, json_value>> members;  ///< object members, in file order
  std::uint64_t line = 0, column = 0;

  bool is(kind k) const { return type == k; }
  /// The member named key of an object, or nullptr.
  const json_value* find(std::string_view key) const {
    for (const auto& m : members)
      if (m.first == key) return &m.second;
    return nullptr;
  }
};

/// Name of a JSON kind, for messages: "null", "a boolean", "a number", ...
inline const char* describe(json_value::kind k) {
  switch (k) {
    case json_value::kind::null: return "null";
    case json_value::kind::boolean: return "a boolean";
    case json_value::kind::number: return "a number";
    case json_value::kind::string: return "a string";
    case json_value::kind::array: return "an array";
    case json_value::kind::object: return "an object";
  }
  return "?";
}

/// Recursive-descent JSON parser over a whole document.
class json_parser {
 public:
  json_parser(std::string_view text, std::string file, std::string id)
      : s_(text), file_(std::move(file)), id_(std::move(id)) {}

  /// Parses the document: one value, then only white space.
  json_value parse() {
    skip_space();
    json_value v = value(0);
    skip_space();
    if (i_ < s_.size()) fail("expected the end of the document after the top-level value");
    return v;
  }

 private:
  static constexpr int max_depth = 200;

  [[noreturn]] void fail(const std::string& what) const {
    RAYPROBE_THROW(parse_error(id_, what, location{file_, line_, column(), 0, false}));
  }
  std::uint64_t column() const { return i_ - line_start_ + 1; }
  std::string found() const {
    if (i_ >= s_.size()) return "the end of the input";
    const unsigned char c = static_cast<unsigned char>(s_[i_]);
    if (c < 0x20 || c >= 0x7f) return "byte " + std::to_string(c);
    return std::string("'") + s_[i_] + "'";
  }
  void skip_space() {
    while (i_ < s_.size()) {
      const char c = s_[i_];
      if (c == '\n') {
        ++i_;
        ++line_;
        line_start_ = i_;
      } else if (c == ' ' || c == '\t' || c == '\r') {
        ++i_;
      } else {
        break;
      }
    }
  }
  bool literal(std::string_view word) {
    if (s_.substr(i_, word.size()) != word) return false;
    i_ += word.size();
    return true;
  }

  json_value value(int depth) {
    if (depth > max_depth) fail("nesting deeper than " + std::to_string(max_depth) + " levels");
    json_value v;
    v.line = line_;
    v.column = column();
    if (i_ >= s_.size()) fail("expected a value, found the end of the input");
    const char c = s_[i_];
    if (c == '{') {
      v.type = json_value::kind::object;
      ++i_;
      skip_space();
      if (i_ < s_.size() && s_[i_] == '}') {
        ++i_;
        return v;
      }
      for (;;) {
        skip_space();
        if (i_ >= s_.size() || s_[i_] != '"') fail("expected a member name in quotes, found " + found());
        std::string k = string_body();
        skip_space();
        if (i_ >= s_.size() || s_[i_] != ':') fail("expected ':' after member name \"" + k + "\", found " + found());
        ++i_;
        skip_space();
        json_value m = value(depth + 1);
        v.members.emplace_back(std::move(k), std::move(m));
        skip_space();
        if (i_ < s_.size() && s_[i_] == ',') {
          ++i_;
          continue;
        }
        if (i_ < s_.size() && s_[i_] == '}') {
          ++i_;
          return v;
        }
        fail("expected ',' or '}' in an object, found " + found());
      }
    }
    if (c == '[') {
      v.type = json_value::kind::array;
      ++i_;
      skip_space();
      if (i_ < s_.size() && s_[i_] == ']') {
        ++i_;
        return v;
      }
      for (;;) {
        skip_space();
        v.items.push_back(value(depth + 1));
        skip_space();
        if (i_ < s_.size() && s_[i_] == ',') {
          ++i_;
          continue;
        }
        if (i_ < s_.size() && s_[i_] == ']') {
          ++i_;
          return v;
        }
        fail("expected ',' or ']' in an array, found " + found());
      }
    }
    if (c == '"') {
      v.type = json_value::kind::string;
      v.string = string_body();
      return v;
    }
    if (literal("true")) {
      v.type = json_value::kind::boolean;
      v.boolean = true;
      return v;
    }
    if (literal("false")) {
      v.type = json_value::kind::boolean;
      return v;
    }
    if (literal("null")) return v;
    v.type = json_value::kind::number;
    if (literal("NaN") || literal("-NaN")) {
      v.number = std::numeric_limits<double>::quiet_NaN();
      return v;
    }
    if (literal("Infinity")) {
      v.number = std::numeric_limits<double>::infinity();
      return v;
    }
    if (literal("-Infinity")) {
      v.number = -std::numeric_limits<double>::infinity();
      return v;
    }
    if (c == '-' || (c >= '0' && c <= '9')) {
      const std::size_t start = i_;
      if (s_[i_] == '-') ++i_;
      auto digits = [&] {
        const std::size_t d = i_;
        while (i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9') ++i_;
        return i_ - d;
      };
      if (i_ < s_.size() && s_[i_] == '0' && i_ + 1 < s_.size() && s_[i_ + 1] >= '0' && s_[i_ + 1] <= '9')
        fail("a number must not start with 0 followed by digits");
      if (digits() == 0) fail("expected a digit in a number, found " + found());
      if (i_ < s_.size() && s_[i_] == '.') {
        ++i_;
        if (digits() == 0) fail("expected a digit after '.', found " + found());
      }
      if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
        ++i_;
        if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
        if (digits() == 0) fail("expected a digit in an exponent, found " + found());
      }
      const auto r = std::from_chars(s_.data() + start, s_.data() + i_, v.number);
      if (r.ec != std::errc() || r.ptr != s_.data() + i_) {
        i_ = start;
        fail("number out of range");
      }
      return v;
    }
    fail("expected a value (object, array, string, number, true, false or null), found " + found());
  }

  static void append_utf8(std::string& out, std::uint32_t cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }
  std::uint32_t hex4() {
    if (i_ + 4 > s_.size()) fail("expected 4 hex digits after \\u, found the end of the input");
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k, ++i_) {
      const char c = s_[i_];
      v <<= 4;
      if (c >= '0' && c <= '9') v |= static_cast<std::uint32_t>(c - '0');
      else if (c >= 'a' && c <= 'f') v |= static_cast<std::uint32_t>(c - 'a' + 10);
      else if (c >= 'A' && c <= 'F') v |= static_cast<std::uint32_t>(c - 'A' + 10);
      else fail("expected a hex digit after \\u, found " + found());
    }
    return v;
  }
  /// A string literal starting at the opening quote; returns its text.
  std::string string_body() {
    ++i_;  // the quote
    std::string out;
    for (;;) {
      if (i_ >= s_.size()) fail("unterminated string: expected '\"', found the end of the input");
      const char c = s_[i_];
      if (c == '"') {
        ++i_;
        return out;
      }
      if (static_cast<unsigned char>(c) < 0x20) fail("control character in a string (expected '\"' or an escape)");
      if (c != '\\') {
        out += c;
        ++i_;
        continue;
      }
      ++i_;
      if (i_ >= s_.size()) fail("expected an escape after '\\', found the end of the input");
      const char e = s_[i_++];
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          std::uint32_t cp = hex4();
          if (cp >= 0xD800 && cp < 0xDC00 && s_.substr(i_, 2) == "\\u") {
            i_ += 2;
            const std::uint32_t lo = hex4();
            if (lo < 0xDC00 || lo >= 0xE000) fail("expected a low surrogate after a high one");
            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          }
          append_utf8(out, cp);
          break;
        }
        default:
          --i_;
          fail("unknown escape '\\" + std::string(1, e) + "' in a string");
      }
    }
  }

  std::string_view s_;
  std::string file_, id_;
  std::size_t i_ = 0;
  std::uint64_t line_ = 1;
  std::size_t line_start_ = 0;
};

/// Parses a JSON document; parse_error with file, line and column on malformed input.
inline json_value parse_json(std::string_view text, const std::string& file, const std::string& id) {
  return json_parser(text, file, id).parse();
}

}  // namespace rayprobe::detail
