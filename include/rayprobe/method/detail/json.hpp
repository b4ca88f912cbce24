#pragma once
/// \file method/detail/json.hpp
/// A small streaming JSON writer (the core layer has no JSON library).

#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "../number.hpp"

namespace rayprobe::detail {

/// Writes JSON with two-space indentation; keys and values in the order given.
class json_writer {
 public:
  explicit json_writer(std::ostream& out) : out_(out) {}

  json_writer& begin_object() { return open('{'); }
  json_writer& end_object() { return close('}'); }
  json_writer& begin_array() { return open('['); }
  json_writer& end_array() { return close(']'); }
  /// The key of the next member of the enclosing object.
  json_writer& key(std::string_view k) {
    separate();
    string_literal(k);
    out_ << ": ";
    after_key_ = true;
    return *this;
  }
  json_writer& value(std::string_view s) {
    separate();
    string_literal(s);
    return *this;
  }
  json_writer& value(const char* s) { return value(std::string_view(s)); }
  json_writer& value(double v) {
    separate();
    if (std::isfinite(v))
      out_ << number::shortest(v);
    else
      out_ << "null";  // JSON has no NaN or infinity
    return *this;
  }
  json_writer& value(std::uint64_t v) {
    separate();
    out_ << v;
    return *this;
  }
  json_writer& value(int v) {
    separate();
    out_ << v;
    return *this;
  }
  json_writer& value(bool v) {
    separate();
    out_ << (v ? "true" : "false");
    return *this;
  }
  json_writer& null() {
    separate();
    out_ << "null";
    return *this;
  }
  /// Ends the document with a newline.
  void finish() { out_ << "\n"; }

 private:
  json_writer& open(char c) {
    separate();
    out_ << c;
    first_.push_back(true);
    return *this;
  }
  json_writer& close(char c) {
    const bool empty = first_.back();
    first_.pop_back();
    if (!empty) newline();
    out_ << c;
    return *this;
  }
  void separate() {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    if (first_.empty()) return;
    if (!first_.back()) out_ << ",";
    first_.back() = false;
    newline();
  }
  void newline() {
    out_ << "\n";
    for (std::size_t i = 0; i < first_.size(); ++i) out_ << "  ";
  }
  void string_literal(std::string_view s) {
    out_ << '"';
    for (unsigned char c : s) {
      switch (c) {
        case '"':
          out_ << "\\\"";
          break;
        case '\\':
          out_ << "\\\\";
          break;
        case '\n':
          out_ << "\\n";
          break;
        case '\r':
          out_ << "\\r";
          break;
        case '\t':
          out_ << "\\t";
          break;
        default:
          if (c < 0x20) {
            const char* hex = "0123456789abcdef";
            out_ << "\\u00" << hex[c >> 4] << hex[c & 15];
          } else {
            out_ << static_cast<char>(c);
          }
      }
    }
    out_ << '"';
  }
  std::ostream& out_;
  std::vector<bool> first_;
  bool after_key_ = false;
};

}  // namespace rayprobe::detail
