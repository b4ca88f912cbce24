#pragma once
/// \file probe/error.hpp
/// rayprobe::error and its subclasses: an id, an optional position, and a message.
///
/// what() reads `[rayprobe.nff] scene.nff:12:7: expected 3 numbers after 'from', found 2`.
/// Built without exceptions, RAYPROBE_THROW prints that text to stderr and aborts.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <utility>

#include "config.hpp"

namespace rayprobe {

/// A place in an input: file name, 1-based line and column (0 = unknown), or a byte offset.
struct location {
  std::string file;          ///< file name as the user gave it; empty if the input has none
  std::uint64_t line = 0;    ///< 1-based line, 0 when not applicable
  std::uint64_t column = 0;  ///< 1-based column, 0 when not applicable
  std::uint64_t offset = 0;  ///< byte offset, used when line is 0 and has_offset is set
  bool has_offset = false;   ///< whether offset is meaningful

  /// `file:line:col`, `file:line`, `file@offset` or `file`; empty when nothing is known.
  std::string str() const {
    std::string s = file;
    if (line != 0) {
      s += (s.empty() ? "" : ":") + std::to_string(line);
      if (column != 0) s += ":" + std::to_string(column);
    } else if (has_offset) {
      s += "@" + std::to_string(offset);
    }
    return s;
  }
  /// True when nothing is known about the place.
  bool empty() const { return file.empty() && line == 0 && !has_offset; }
  /// A location at a byte offset in a file.
  static location at_offset(std::string f, std::uint64_t off) {
    location l;
    l.file = std::move(f);
    l.offset = off;
    l.has_offset = true;
    return l;
  }
};

/// Base of every error rayprobe reports; id() names the component, e.g. "rayprobe.nff".
class error : public std::runtime_error {
 public:
  error(std::string id, std::string message, location where = {})
      : std::runtime_error(compose(id, message, where)),
        id_(std::move(id)),
        message_(std::move(message)),
        where_(std::move(where)) {}

  /// The component id, e.g. "rayprobe.nff".
  const std::string& id() const noexcept { return id_; }
  /// The message without id and position.
  const std::string& message() const noexcept { return message_; }
  /// Where in the input the problem is (may be empty).
  const location& where() const noexcept { return where_; }

 private:
  static std::string compose(const std::string& id, const std::string& message,
                             const location& where) {
    std::string s = "[" + id + "] ";
    if (!where.empty()) s += where.str() + ": ";
    return s + message;
  }
  std::string id_;
  std::string message_;
  location where_;
};

/// Malformed input text or data (NFF, glTF, command-line values).
class parse_error : public error {
 public:
  using error::error;
};
/// A file could not be opened, read or written.
class io_error : public error {
 public:
  using error::error;
};
/// A recording that is truncated, corrupt, or belongs to another run.
class format_error : public error {
 public:
  using error::error;
};
/// A replay whose queries no longer match the recording.
class divergence_error : public error {
 public:
  using error::error;
};
/// A call that breaks an API precondition or asks for something impossible.
class usage_error : public error {
 public:
  using error::error;
};
/// Not enough memory or disk for what was asked, found before allocating.
class resource_error : public error {
 public:
  using error::error;
};

namespace detail {
/// Throws e, or, without exception support, prints it and aborts.
template <class E>
[[noreturn]] void raise(E&& e) {
#if RAYPROBE_HAS_EXCEPTIONS
  throw std::forward<E>(e);
#else
  std::fprintf(stderr, "%s\n", e.what());
  std::fflush(stderr);
  std::abort();
#endif
}
}  // namespace detail

}  // namespace rayprobe

/// Throws the error expression given (or aborts with its message when exceptions are off).
#define RAYPROBE_THROW(...) ::rayprobe::detail::raise(__VA_ARGS__)
