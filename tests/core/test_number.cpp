#include <catch2/catch.hpp>
#include <rayprobe/method/number.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {
std::string printf_of(const char* format, int precision, double v) {
  char buf[512];
  std::snprintf(buf, sizeof buf, format, precision, v);
  return buf;
}

// Doubles across the exponent range and the ones reports meet: integers, halves (ties of
// rounding), tiny and huge, negative, and random bit patterns.
std::vector<double> sample() {
  std::vector<double> v{0.0,    -0.0,   1.0,    0.5,     2.5,    -2.5,   0.125,  1e-6,
                        1e-4,   9.9995, 123.45, 1234567, 1e21,   1e-300, 5e-324, 0.1,
                        1.0 / 3, 2.0 / 3, 1e15 + 0.3, -7.75e-5};
  std::uint64_t x = 0x9E3779B97F4A7C15ull;
  for (int i = 0; i < 2000; ++i) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    double d;
    std::memcpy(&d, &x, sizeof d);
    if (std::isfinite(d)) v.push_back(d);
    v.push_back(static_cast<double>(x % 1000000) / 1000.0);  // a figure of a table
  }
  return v;
}
}  // namespace

TEST_CASE("number: general, fixed and significant write what printf writes in the C locale") {
  // The process runs in the C locale here, so printf is the reference; number's functions use
  // std::to_chars, which no locale changes (a renderer that sets a decimal comma gets the same).
  int checked = 0;
  for (const double v : sample()) {
    CHECK(rayprobe::number::general(v, 17) == printf_of("%.*g", 17, v));
    CHECK(rayprobe::number::general(v, 6) == printf_of("%.*g", 6, v));
    if (std::fabs(v) < 1e30) {
      const std::string f = printf_of("%.*f", 2, v);
      // fixed drops a negative zero's sign ("-0.00" reads "0.00" in a table)
      CHECK(rayprobe::number::fixed(v, 2) == (f == "-0.00" ? std::string("0.00") : f));
    }
    ++checked;
  }
  CHECK(checked > 2000);
  CHECK(rayprobe::number::significant(0.012345, 3) == "0.0123");
  CHECK(rayprobe::number::significant(15.54, 3) == "15.5");
  CHECK(rayprobe::number::significant(1.5e-7, 3) == "1.50e-07");
  CHECK(rayprobe::number::significant(2.5e8, 2) == "2.5e+08");
  CHECK(rayprobe::number::general(HUGE_VAL, 17) == "inf");
  CHECK(rayprobe::number::fixed(-0.0001, 1) == "0.0");
}
