#pragma once
/// \file scene/detail/nff_lexer.hpp
/// The NFF tokenizer: whitespace-separated words read from a stream in blocks, each with its
/// 1-based line and column; newlines are whitespace like any other, so an entity may span any
/// number of lines. A `#` where a word could start begins a comment to the end of the line; inside
/// a word it is part of the word, so that MSVC's `1.#INF` or `3#x` is an error, never the number 1
/// or 3. Memory: one block and one token.

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <istream>
#include <string>
#include <system_error>

#include "../../probe/error.hpp"

namespace rayprobe::scene::detail {

/// One word of the input and where it starts.
struct nff_token {
  std::string text;
  std::uint64_t line = 0;
  std::uint64_t column = 0;
};

/// Reads tokens from a stream, with one token of lookahead.
class nff_lexer {
 public:
  /// Longest token accepted; a longer run of non-blank bytes is not NFF.
  static constexpr std::size_t max_token = 256;

  nff_lexer(std::istream& in, std::string file) : in_(in), file_(std::move(file)) {
    buf_.resize(block);
  }

  /// The file name used in error positions.
  const std::string& file() const { return file_; }

  /// True when a token is available (then tok() is it); false at the end of the input.
  bool peek() {
    if (has_) return true;
    has_ = scan();
    return has_;
  }
  /// The token peek() found.
  const nff_token& tok() const { return tok_; }
  /// Drops the current token so that the next peek() reads a new one.
  void consume() { has_ = false; }

  /// The position just after the last byte read (for errors at the end of the input).
  location end_location() const { return location{file_, line_, column_at(pos_)}; }
  /// The position of the current token.
  location here() const { return location{file_, tok_.line, tok_.column}; }

  /// Throws a parse_error at the given place.
  [[noreturn]] void fail(const std::string& message, const location& where) const {
    RAYPROBE_THROW(parse_error("rayprobe.nff", message, where));
  }

 private:
  static constexpr std::size_t block = 1 << 16;

  static bool blank(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
  }

  std::uint64_t column_at(std::size_t pos) const { return base_ + pos - line_start_ + 1; }

  // Reads the next block; false at the end of the input.
  bool refill() {
    if (eof_) return false;
    base_ += len_;
    pos_ = 0;
    in_.read(&buf_[0], static_cast<std::streamsize>(buf_.size()));
    len_ = static_cast<std::size_t>(in_.gcount());
    if (len_ == 0) {
      eof_ = true;
      if (in_.bad())
        RAYPROBE_THROW(io_error("rayprobe.nff", "reading the input failed", end_location()));
      return false;
    }
    if (first_block_) {
      first_block_ = false;
      if (len_ >= 3 && buf_[0] == '\xEF' && buf_[1] == '\xBB' && buf_[2] == '\xBF') {
        pos_ = 3;  // a UTF-8 byte order mark is not part of line 1
        line_start_ = 3;
      }
    }
    return true;
  }

  bool scan() {
    for (;;) {  // skip blanks and comments
      if (pos_ == len_ && !refill()) return false;
      const char c = buf_[pos_];
      if (c == '\n') {
        ++pos_;
        ++line_;
        line_start_ = base_ + pos_;
      } else if (c == '#') {
        for (;;) {  // to the end of the line; the newline itself is handled above
          const void* nl = std::memchr(&buf_[pos_], '\n', len_ - pos_);
          if (nl != nullptr) {
            pos_ = static_cast<std::size_t>(static_cast<const char*>(nl) - buf_.data());
            break;
          }
          pos_ = len_;
          if (!refill()) return false;
        }
      } else if (blank(c)) {
        ++pos_;
      } else {
        break;
      }
    }
    tok_.text.clear();
    tok_.line = line_;
    tok_.column = column_at(pos_);
    for (;;) {  // a token may continue into the next block
      const std::size_t start = pos_;
      while (pos_ < len_ && !blank(buf_[pos_])) ++pos_;
      if (tok_.text.size() + (pos_ - start) > max_token)
        fail("token longer than " + std::to_string(max_token) + " characters", here());
      tok_.text.append(buf_, start, pos_ - start);
      if (pos_ < len_ || !refill()) break;
    }
    return true;
  }

  std::istream& in_;
  std::string file_;
  std::string buf_;
  std::size_t pos_ = 0;           // next byte in buf_
  std::size_t len_ = 0;           // bytes in buf_
  std::uint64_t base_ = 0;        // offset in the input of buf_[0]
  std::uint64_t line_start_ = 0;  // offset in the input of the current line's first byte
  bool eof_ = false;
  bool first_block_ = true;
  std::uint64_t line_ = 1;
  nff_token tok_;
  bool has_ = false;
};

/// How a token reads as a number.
enum class nff_number_status { ok, not_a_number, malformed, non_finite, out_of_range };

/// `'text'` for messages, shortened and with non-printable bytes as \xNN.
inline std::string nff_quote(const std::string& text) {
  static const char hex[] = "0123456789abcdef";
  std::string q = "'";
  std::size_t n = 0;
  for (const char ch : text) {
    if (++n > 32) {
      q += "...";
      break;
    }
    const auto u = static_cast<unsigned char>(ch);
    if (u >= 0x20 && u < 0x7f && ch != '\\') {
      q += ch;
    } else {
      q += "\\x";
      q += hex[u >> 4];
      q += hex[u & 15];
    }
  }
  return q + "'";
}

/// Parses a whole token as a finite double in the forms printf and people write (`1e-05`, `-0`,
/// `.5`, `+2`); never accepts hexadecimal, `nan` or `inf`.
inline nff_number_status nff_parse_double(const std::string& text, double& value) {
  const char* first = text.data();
  const char* last = first + text.size();
  const char* p = first;
  if (p != last && (*p == '+' || *p == '-')) ++p;
  if (p == last) return nff_number_status::not_a_number;
  const char c0 = *p;
  if (c0 == 'n' || c0 == 'N' || c0 == 'i' || c0 == 'I') {
    // nan, nan(...), inf, infinity in any case: numbers, but not finite ones.
    std::string rest;
    for (const char* q = p; q != last && rest.size() < 9; ++q)
      rest += static_cast<char>(*q >= 'A' && *q <= 'Z' ? *q - 'A' + 'a' : *q);
    if (rest.rfind("nan", 0) == 0 || rest == "inf" || rest == "infinity")
      return nff_number_status::non_finite;
    return nff_number_status::not_a_number;
  }
  if (!((c0 >= '0' && c0 <= '9') || c0 == '.')) return nff_number_status::not_a_number;
  // A leading '+' is not accepted by from_chars; the sign of '-' is.
  const char* start = (*first == '+') ? first + 1 : first;
  if (start != first && start != last && (*start == '-' || *start == '+'))
    return nff_number_status::malformed;
  double v = 0;
  const auto r = std::from_chars(start, last, v, std::chars_format::general);
  if (r.ec == std::errc::result_out_of_range) return nff_number_status::out_of_range;
  if (r.ec != std::errc() || r.ptr != last) return nff_number_status::malformed;
  if (!(v - v == 0)) return nff_number_status::non_finite;
  value = v;
  return nff_number_status::ok;
}

/// Parses a whole token as a decimal integer (optional sign, digits only).
inline bool nff_parse_int(const std::string& text, long long& value) {
  const char* first = text.data();
  const char* last = first + text.size();
  if (first != last && *first == '+') ++first;
  if (first == last) return false;
  const auto r = std::from_chars(first, last, value);
  return r.ec == std::errc() && r.ptr == last;
}

}  // namespace rayprobe::scene::detail
