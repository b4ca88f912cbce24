// A renderer's traversal defined in a header, in its class (an inline function): compiled in a
// file with the hooks off and in one with them on, the program holds two definitions of one
// function, and the linker silently keeps one.
#pragma once
#include <rayprobe/probe/hooks.hpp>

struct odr_world {
  virtual ~odr_world() = default;
  /// Hits the ray `x` when x is a multiple of 3 (object x / 3): one step and one test.
  __attribute__((noinline)) virtual int hit(int x) const {
    RAYPROBE_STEP_LEAF(1);
    RAYPROBE_TEST(x % 3 == 0);
    return x % 3 == 0 ? x / 3 : -1;
  }
};
