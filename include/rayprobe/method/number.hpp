#pragma once
/// \file method/number.hpp
/// Locale-independent number formatting for reports.

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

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

/// v with a fixed number of decimals ("12.30" for 2).
inline std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return shortest(v);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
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
  char buf[64];
  if (a >= 1e-4 && a < 1e6) {
    int mag = static_cast<int>(std::floor(std::log10(a)));
    int dec = digits - 1 - mag;
    if (dec < 0) dec = 0;
    std::snprintf(buf, sizeof buf, "%.*f", dec, v);
  } else {
    std::snprintf(buf, sizeof buf, "%.*e", digits - 1, v);
  }
  return buf;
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
