#pragma once
/// \file scene/detail/nff_print.hpp
/// A buffered text sink that prints numbers exactly as the SPD library's printf calls do
/// (`%g` for reals, `%d` for integers), so our NFF output matches the SPD programs' byte for byte;
/// also used by the POV-Ray writer, which prints reals exactly (shortest round-trip form).

#include <charconv>
#include <ostream>
#include <string>
#include <system_error>

#include "../../probe/error.hpp"

namespace rayprobe::scene::detail {

/// Collects text in a block and hands it to an ostream when the block is full or on flush().
class nff_printer {
 public:
  /// Prints into out; `id` names the component in the io_error thrown when writing fails.
  nff_printer(std::ostream& out, const char* id) : out_(out), id_(id) { buf_.reserve(block + 64); }
  nff_printer(const nff_printer&) = delete;
  nff_printer& operator=(const nff_printer&) = delete;

  /// Appends text verbatim.
  nff_printer& text(const char* s) {
    buf_ += s;
    return maybe_flush();
  }
  /// Appends one character.
  nff_printer& ch(char c) {
    buf_ += c;
    return maybe_flush();
  }
  /// Appends `printf("%g", v)`; to_chars with general format and precision 6 is specified to
  /// print exactly that (in the C locale), several times faster than snprintf.
  nff_printer& g(double v) {
    char tmp[40];
    const auto r = std::to_chars(tmp, tmp + sizeof tmp, v, std::chars_format::general, 6);
    buf_.append(tmp, r.ec == std::errc() ? static_cast<std::size_t>(r.ptr - tmp) : 0);
    return maybe_flush();
  }
  /// Appends the shortest decimal text that reads back as exactly v.
  nff_printer& shortest(double v) {
    char tmp[40];
    const auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
    buf_.append(tmp, r.ec == std::errc() ? static_cast<std::size_t>(r.ptr - tmp) : 0);
    return maybe_flush();
  }
  /// Appends `printf("%d", v)` for any integer up to 64 bits.
  nff_printer& d(long long v) {
    buf_ += std::to_string(v);
    return maybe_flush();
  }
  /// Hands everything buffered to the stream and checks that it was accepted.
  void flush() {
    if (!buf_.empty()) {
      out_.write(buf_.data(), static_cast<std::streamsize>(buf_.size()));
      buf_.clear();
    }
    out_.flush();
    if (!out_) RAYPROBE_THROW(io_error(id_, "writing the output stream failed"));
  }

 private:
  static constexpr std::size_t block = 1 << 16;
  nff_printer& maybe_flush() {
    if (buf_.size() >= block) {
      out_.write(buf_.data(), static_cast<std::streamsize>(buf_.size()));
      buf_.clear();
      if (!out_) RAYPROBE_THROW(io_error(id_, "writing the output stream failed"));
    }
    return *this;
  }
  std::ostream& out_;
  const char* id_;
  std::string buf_;
};

}  // namespace rayprobe::scene::detail
