#include <rayprobe/method/measure.hpp>
#include <rayprobe/rayprobe.hpp>

#include <cstdint>
#include <cstdio>
#include <string>

// The probe and rayprobe::measure on a renderer of 12 queries: x = 0..11 hits object x / 3 when x
// is a multiple of 3; the "RSA" enters one leaf of 4 objects and tests them all.
static std::string measure_with_probe() {
  struct hit {
    int id = -1;
  };
  auto probe =
      rayprobe::make_probe<int, hit>([](const hit& h) { return h.id; },
                                     [](int id, const int& x, hit& h) {
                                       h.id = x % 3 == 0 && id == x / 3 ? id : -1;
                                       return h.id >= 0;
                                     },
                                     [](const int& x) { return rayprobe::fingerprint_of(x); });
  rayprobe::renderer r;
  r.render = [&] {
    std::uint64_t sum = 0;
    for (int x = 0; x < 12; ++x) {
      hit h;
      sum = sum * 3 + probe.shoot(rayprobe::query_kind::primary, x, h, [](const int& q, hit& out) {
        RAYPROBE_STEP_LEAF(4);
        for (int k = 0; k < 4; ++k) RAYPROBE_TEST(q % 3 == 0 && k == 0);
        out.id = q % 3 == 0 ? q / 3 : -1;
        return out.id >= 0;
      });
    }
    return sum;
  };
  rayprobe::measure_settings s;
  s.repeats = 2;
  try {
    const rayprobe::minimum_test_output row = rayprobe::measure(probe, r, s);
    char buf[80];
    std::snprintf(buf, sizeof buf, "probe: NRAYS=%.0f rITM=%.2f", row.NRAYS.value(),
                  row.rITM.value());
    return buf;
  } catch (const rayprobe::error& e) {
    return std::string("probe refused: ") + e.what();
  }
}

int main() {
  auto test = rayprobe::count_tests([](int x) { return x % 3 == 0; });
  auto query = rayprobe::count_queries([&](int x) { return test(x); });
  int hits = 0;
  for (int i = 0; i < 9; ++i) hits += query(rayprobe::query_kind::primary, i) ? 1 : 0;
  const rayprobe::counts c = rayprobe::totals();
  std::printf("enabled=%d queries=%llu hits=%llu\n", rayprobe::enabled ? 1 : 0,
              static_cast<unsigned long long>(c.queries()),
              static_cast<unsigned long long>(c.hits()));
  std::printf("%s\n", measure_with_probe().c_str());
  const bool ok = hits == 3 && (!rayprobe::enabled || (c.queries() == 9 && c.hits() == 3));
  return ok ? 0 : 1;
}
