// The file with the hooks on measures the renderer through the probe; with the hooks-off copy of
// the traversal kept by the linker, the protocol refuses the counted run (exit 1 and its error).
#include <rayprobe/method/measure.hpp>

#include <cstdio>

#include "world.hpp"

int odr_hit_hooks_off(int x);

int main() {
  struct hit {
    int id = -1;
  };
  odr_world world;
  auto probe =
      rayprobe::make_probe<int, hit>([](const hit& h) { return h.id; },
                                     [](int id, const int& x, hit& h) {
                                       h.id = x == 3 * id ? id : -1;
                                       return h.id >= 0;
                                     },
                                     [](const int& x) { return rayprobe::fingerprint_of(x); });
  rayprobe::renderer r;
  r.render = [&] {
    std::uint64_t sum = 0;
    for (int x = 0; x < 300; ++x) {
      hit h;
      sum += probe.shoot(rayprobe::query_kind::primary, x, h, [&](const int& q, hit& out) {
        out.id = world.hit(q);
        return out.id >= 0;
      });
    }
    return sum;
  };
  try {
    const rayprobe::minimum_test_output row = rayprobe::measure(probe, r);
    std::printf("measured: %.0f queries, N̄TS %.2f (hooks-off copy used elsewhere: %d)\n",
                row.NRAYS.value(), row.NTS.value(), odr_hit_hooks_off(3));
    return 0;
  } catch (const rayprobe::error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
