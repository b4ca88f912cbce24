// One translation unit compiled twice into the core test program: with the hooks on
// (HOOKS_TU_FORCE=1) and off (HOOKS_TU_FORCE=0). Each defines its own entry point.
#ifdef HOOKS_TU_FORCE
#undef RAYPROBE_ENABLE
#define RAYPROBE_ENABLE HOOKS_TU_FORCE
#endif
#include <rayprobe/probe/decorators.hpp>
#include <rayprobe/probe/hooks.hpp>

#include <cstdint>
#include <vector>

namespace {
int side_effects = 0;
int touch() { return ++side_effects; }
}  // namespace

/// A tiny traversal: `n` queries, each one inner step, two leaves (one empty) and three tests of
/// which one succeeds; also a decorated test callable and a decorated query. Returns how often
/// the hook arguments were evaluated (0 when the hooks are off).
int HOOKS_TU_NAME(int n, bool* compiled_on) {
  side_effects = 0;
  *compiled_on = rayprobe::enabled;
  auto test = rayprobe::count_tests([](int x) { return x % 2 == 0; });
  auto query = rayprobe::count_queries([&](int x) { return test(x); });
  for (int i = 0; i < n; ++i) {
    RAYPROBE_QUERY_BEGIN(rayprobe::query_kind::primary);
    RAYPROBE_STEP_GENERIC();
    RAYPROBE_STEP_LEAF(0);
    RAYPROBE_STEP_LEAF(touch() > 0 ? 3 : 0);
    RAYPROBE_TEST(false);
    RAYPROBE_TEST(true);
    RAYPROBE_TEST(false);
    RAYPROBE_QUERY_END(true);
    (void)query(rayprobe::query_kind::shadow, i);
  }
  RAYPROBE_NODE_NEW();
  RAYPROBE_NODE_DELETE();
  RAYPROBE_FLUSH();
  return side_effects;
}
