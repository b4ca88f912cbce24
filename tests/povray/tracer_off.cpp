// The POV-Ray-style tracer compiled with the adapter's hooks off (RAYPROBE_ENABLE=0).
#undef RAYPROBE_ENABLE
#define RAYPROBE_ENABLE 0
#include "tracer_off.hpp"
#include "povray_style.hpp"

static int evaluated = 0;
[[maybe_unused]] static const void* touch() {
  ++evaluated;
  return nullptr;
}

rayprobe::tp::image render_hooks_off(const rayprobe::scene::scene& s, int res,
                                     int* hook_arguments) {
  povray_style::Options opt;
  opt.width = opt.height = res;
  povray_style::Scene scene(s, opt);
  povray_style::Tracer tracer(scene);
  evaluated = 0;
  RAYPROBE_POV_TEST(unused, touch());
  RAYPROBE_POV_STEP_LEAF(touch() != nullptr);
  RAYPROBE_POV_CACHE_HIT(touch(), touch(), touch(), evaluated++,
                         [](const void*) { return touch() != nullptr; });
  *hook_arguments = evaluated;
  return tracer.render();
}
