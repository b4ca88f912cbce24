#pragma once
/// \file detail/hash.hpp
/// FNV-1a (fingerprints), CRC-32 (block checksums), and the bits of numbers quantised to float
/// (query fingerprints).

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

#if defined(__SSE2__) && (defined(__x86_64__) || defined(_M_X64))
#include <emmintrin.h>
#define RAYPROBE_SSE2_PAIRS 1
#endif

namespace rayprobe::detail {

/// 64-bit FNV-1a over bytes, continuing from h.
inline std::uint64_t fnv1a64(const void* data, std::size_t n, std::uint64_t h = 0xcbf29ce484222325ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

/// CRC-32 (IEEE 802.3, reflected, as zlib) over bytes, continuing from crc.
inline std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc = 0) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  const auto* p = static_cast<const unsigned char*>(data);
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

/// The bits of v as a float, with -0 as +0 (adding +0 turns -0 into +0 and leaves every other
/// value as it is).
inline std::uint32_t float_bits(double v) {
  const float f = static_cast<float>(v) + 0.0f;
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  return bits;
}

/// float_bits(a) | float_bits(b) << 32, portably.
inline std::uint64_t float_pair_bits_portable(double a, double b) {
  return float_bits(a) | std::uint64_t{float_bits(b)} << 32;
}

/// float_bits(a) | float_bits(b) << 32, in one conversion of the pair where SSE2 has it (the
/// same rounding as two scalar conversions).
inline std::uint64_t float_pair_bits(double a, double b) {
#ifdef RAYPROBE_SSE2_PAIRS
  const __m128 f = _mm_add_ps(_mm_cvtpd_ps(_mm_set_pd(b, a)), _mm_setzero_ps());
  return static_cast<std::uint64_t>(_mm_cvtsi128_si64(_mm_castps_si128(f)));
#else
  return float_pair_bits_portable(a, b);
#endif
}

}  // namespace rayprobe::detail
