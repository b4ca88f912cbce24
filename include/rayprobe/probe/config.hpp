#pragma once
/// \file probe/config.hpp
/// Compile-time switches: RAYPROBE_ENABLE (hooks and decorators on/off) and exception support.

// RAYPROBE_ENABLE: 1, hooks count (while the run-time switch is on); 0, every hook is ((void)0)
// and every decorator the plain type. A file may set it before its first rayprobe include; the
// build's default comes from RAYPROBE_ENABLE_DEFAULT (which the CMake option puts on every file of
// a target linking rayprobe), so such a file compiles without a redefinition warning.
#ifndef RAYPROBE_ENABLE
#ifdef RAYPROBE_ENABLE_DEFAULT
#define RAYPROBE_ENABLE RAYPROBE_ENABLE_DEFAULT
#else
#define RAYPROBE_ENABLE 1
#endif
#endif

#if defined(__cpp_exceptions) || defined(__EXCEPTIONS) || defined(_CPPUNWIND)
#define RAYPROBE_HAS_EXCEPTIONS 1
#else
#define RAYPROBE_HAS_EXCEPTIONS 0
#endif

#if defined(__GNUC__) || defined(__clang__)
// Forced inlining only where the compiler optimises: at -O0 (the sanitizer builds) it buys no
// speed and costs compile time (test_bvh.cpp under ASan: 17.2 s with it, 9.4 s without).
#if defined(__OPTIMIZE__)
#define RAYPROBE_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define RAYPROBE_ALWAYS_INLINE inline
#endif
#define RAYPROBE_COLD __attribute__((noinline, cold))
#define RAYPROBE_NOINLINE __attribute__((noinline))
#define RAYPROBE_LIKELY(x) __builtin_expect(!!(x), 1)
#define RAYPROBE_UNLIKELY(x) __builtin_expect(!!(x), 0)
#else
#define RAYPROBE_ALWAYS_INLINE inline
#define RAYPROBE_COLD
#define RAYPROBE_NOINLINE
#define RAYPROBE_LIKELY(x) (x)
#define RAYPROBE_UNLIKELY(x) (x)
#endif

// Definitions whose body depends on RAYPROBE_ENABLE live in an inline namespace named after the
// setting, so an enabled and a disabled translation unit can be linked into one program without
// breaking the one-definition rule.
#if RAYPROBE_ENABLE
#define RAYPROBE_SWITCHED_BEGIN inline namespace hooks_on {
#else
#define RAYPROBE_SWITCHED_BEGIN inline namespace hooks_off {
#endif
#define RAYPROBE_SWITCHED_END }

namespace rayprobe {
/// True when this translation unit was compiled with RAYPROBE_ENABLE=1.
inline constexpr bool enabled = RAYPROBE_ENABLE != 0;
}  // namespace rayprobe
