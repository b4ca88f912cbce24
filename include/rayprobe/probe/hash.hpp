#pragma once
/// \file probe/hash.hpp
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

namespace rayprobe::hash {

/// 64-bit FNV-1a over bytes, continuing from h.
inline std::uint64_t fnv1a64(const void* data, std::size_t n,
                             std::uint64_t h = 0xcbf29ce484222325ull) {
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

/// The sum mod 2^32 of (float_bits(v[i]) ^ k[i]) * m[i] over eight numbers, portably.
inline std::uint32_t float_terms8_portable(const double* v, const std::uint32_t* k,
                                           const std::uint32_t* m) {
  std::uint32_t s = 0;
  for (int i = 0; i < 8; ++i) s += (float_bits(v[i]) ^ k[i]) * m[i];
  return s;
}

/// The same sum, in four conversions and four vector multiplies where SSE2 has them (the low 32
/// bits of a 64-bit product are the 32-bit product; of a 64-bit sum, the 32-bit sum).
inline std::uint32_t float_terms8(const double* v, const std::uint32_t* k, const std::uint32_t* m) {
#ifdef RAYPROBE_SSE2_PAIRS
  const __m128 zero = _mm_setzero_ps();
  const __m128 lo = _mm_add_ps(
      _mm_movelh_ps(_mm_cvtpd_ps(_mm_loadu_pd(v)), _mm_cvtpd_ps(_mm_loadu_pd(v + 2))), zero);
  const __m128 hi = _mm_add_ps(
      _mm_movelh_ps(_mm_cvtpd_ps(_mm_loadu_pd(v + 4)), _mm_cvtpd_ps(_mm_loadu_pd(v + 6))), zero);
  const auto load = [](const std::uint32_t* p) {
    return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  };
  const __m128i a = _mm_xor_si128(_mm_castps_si128(lo), load(k));
  const __m128i b = _mm_xor_si128(_mm_castps_si128(hi), load(k + 4));
  const __m128i ma = load(m), mb = load(m + 4);
  // Lanes 0 and 2, then 1 and 3 (shifted down), of each half.
  const __m128i s =
      _mm_add_epi64(_mm_add_epi64(_mm_mul_epu32(a, ma),
                                  _mm_mul_epu32(_mm_srli_epi64(a, 32), _mm_srli_epi64(ma, 32))),
                    _mm_add_epi64(_mm_mul_epu32(b, mb),
                                  _mm_mul_epu32(_mm_srli_epi64(b, 32), _mm_srli_epi64(mb, 32))));
  return static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm_add_epi64(s, _mm_unpackhi_epi64(s, s))));
#else
  return float_terms8_portable(v, k, m);
#endif
}

}  // namespace rayprobe::hash
