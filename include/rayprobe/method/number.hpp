#pragma once
/// \file method/number.hpp
/// Locale-independent number formatting for reports: std::to_chars, never printf (whose decimal
/// point follows the C locale a renderer may have set).

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <system_error>

namespace rayprobe::number {

/// Shortest text that reads back as exactly v ("0.5", "31", "1e-07"); "nan"/"inf" for those.
inline std::string shortest(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (v == 0) return "0";
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

namespace detail {
/// v in `format` with `precision`, as printf would in the C locale ("%.*f", "%.*e", "%.*g").
inline std::string chars(double v, std::chars_format format, int precision) {
  char buf[400];  // room for the largest double in fixed notation with 17 decimals
  const auto r = std::to_chars(buf, buf + sizeof buf, v, format, precision);
  return r.ec == std::errc() ? std::string(buf, r.ptr) : std::string("?");
}
}  // namespace detail

/// v as printf's "%.{precision}g" in the C locale ("0.10000000000000001" for 17): the text
/// a file format or a message takes whatever the locale.
inline std::string general(double v, int precision) {
  if (!std::isfinite(v)) return shortest(v);
  return detail::chars(v, std::chars_format::general, precision);
}

/// v with a fixed number of decimals ("12.30" for 2).
inline std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return shortest(v);
  std::string s = detail::chars(v, std::chars_format::fixed, decimals);
  if (s == "-0" || s.rfind("-0.", 0) == 0) {  // no negative zero in tables
    bool zero = true;
    for (char c : s)
      if (c >= '1' && c <= '9') zero = false;
    if (zero) s.erase(0, 1);
  }
  return s;
}

/// v with `digits` significant digits, fixed notation for 1e-4 <= |v| < 1e6 ("0.01234", "15.5").
inline std::string significant(double v, int digits) {
  if (!std::isfinite(v)) return shortest(v);
  if (v == 0) return "0";
  const double a = std::fabs(v);
  if (a >= 1e-4 && a < 1e6) {
    int mag = static_cast<int>(std::floor(std::log10(a)));
    int dec = digits - 1 - mag;
    if (dec < 0) dec = 0;
    return detail::chars(v, std::chars_format::fixed, dec);
  }
  return detail::chars(v, std::chars_format::scientific, digits - 1);
}

/// A 64-bit value as 16 hexadecimal digits (a hash, a digest).
inline std::string hex64(std::uint64_t v) {
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

/// An unsigned integer.
inline std::string integer(std::uint64_t v) { return std::to_string(v); }

}  // namespace rayprobe::number
