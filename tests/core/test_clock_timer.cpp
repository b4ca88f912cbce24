#include <catch2/catch.hpp>
#include <rayprobe/probe/clock.hpp>
#include <rayprobe/probe/timer.hpp>

#include <cmath>
#include <cstdint>

namespace {
// A clock the test moves by hand: timers over it are exactly predictable.
struct fake_clock {
  static inline std::uint64_t t = 0;
  static std::uint64_t now() { return t; }
  static double seconds_per_tick() { return 1e-9; }
  static const char* name() { return "fake"; }
};

template <class Clock>
void busy_for(std::uint64_t ns) {
  const std::uint64_t t0 = rayprobe::steady_clock::now();
  volatile double x = 1;
  while (rayprobe::steady_clock::now() - t0 < ns) x = x * 1.0000001;
}
}  // namespace

TEST_CASE("steady and thread CPU clocks advance") {
  const auto s0 = rayprobe::steady_clock::now();
  const auto c0 = rayprobe::thread_cpu_clock::now();
  busy_for<rayprobe::steady_clock>(3000000);
  CHECK(rayprobe::steady_clock::now() - s0 >= 3000000);
  CHECK(rayprobe::thread_cpu_clock::now() > c0);
  CHECK(rayprobe::thread_cpu_clock::native());
}

TEST_CASE("cycle clock is calibrated against the steady clock") {
  const double spt = rayprobe::cycle_clock::seconds_per_tick();
  REQUIRE(spt > 0);
  if (rayprobe::cycle_clock::native()) {
    CHECK(spt > 1e-11);  // below 100 GHz
    CHECK(spt < 1e-7);   // above 10 MHz
    CHECK(std::string(rayprobe::cycle_clock::name()) == "cycles");
  } else {
    CHECK(spt == 1e-9);
    CHECK(std::string(rayprobe::cycle_clock::name()) == "steady");
  }
  // The same interval measured by both clocks at once must agree. Each cycle-clock read is
  // bracketed by two steady-clock reads, so the steady clock bounds the interval the cycle clock
  // measured from below and above whatever the machine does meanwhile: a preemption between the
  // reads widens the bounds, it does not move the answer out of them. An interval whose brackets
  // are wider than 0.5% of it is measured again.
  double lo = 0, hi = 0, by_cycles = 0;
  for (int attempt = 0; attempt < 20; ++attempt) {
    const auto w0a = rayprobe::steady_clock::now();
    const auto c0 = rayprobe::cycle_clock::now();
    const auto w0b = rayprobe::steady_clock::now();
    busy_for<rayprobe::steady_clock>(20000000);
    const auto w1a = rayprobe::steady_clock::now();
    const auto c1 = rayprobe::cycle_clock::now();
    const auto w1b = rayprobe::steady_clock::now();
    by_cycles = static_cast<double>(c1 - c0) * spt;
    lo = static_cast<double>(w1a - w0b) * 1e-9;
    hi = static_cast<double>(w1b - w0a) * 1e-9;
    if (hi - lo <= 0.005 * lo) break;
  }
  INFO("steady clock: " << lo << " to " << hi << " s, cycle clock: " << by_cycles << " s");
  REQUIRE(hi - lo <= 0.005 * lo);
  // 0.2% beyond the brackets for the calibration's own error (a clock 1% off fails).
  CHECK(by_cycles >= lo * 0.998);
  CHECK(by_cycles <= hi * 1.002);
}

TEST_CASE("clock overhead and resolution are measured") {
  const auto o = rayprobe::measure_overhead<rayprobe::cycle_clock>(11, 200);
  CHECK(o.min_seconds > 0);
  CHECK(o.median_seconds >= o.min_seconds);
  CHECK(o.min_seconds < 1e-5);
  const auto s = rayprobe::measure_overhead<rayprobe::steady_clock>(11, 200);
  CHECK(s.resolution_seconds > 0);
  CHECK(s.resolution_seconds < 1e-3);
}

TEST_CASE("stopwatch and scoped timer on a clock moved by hand") {
  fake_clock::t = 100;
  rayprobe::stopwatch<fake_clock> w;
  fake_clock::t = 600;
  CHECK(w.ticks() == 500);
  CHECK(w.seconds() == Approx(500e-9));
  std::uint64_t acc = 7;
  {
    rayprobe::scoped_timer<fake_clock> s(acc);
    fake_clock::t += 40;
  }
  CHECK(acc == 47);
}

TEST_CASE("sampling timer: every call timed gives the exact total") {
  rayprobe::sampling_timer<fake_clock> st(1);
  std::uint64_t truth = 0;
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t cost = 10 + (i * 37) % 91;
    truth += cost;
    const int r = st(
        [&](int x) {
          fake_clock::t += cost;
          return x + 1;
        },
        i);
    REQUIRE(r == i + 1);
  }
  const auto e = st.estimate();
  CHECK(e.calls == 100);
  CHECK(e.sampled == 100);
  CHECK(e.seconds == Approx(static_cast<double>(truth) * 1e-9));
  CHECK(e.std_error == 0);
}

TEST_CASE("sampling timer: every k-th call, scaled up, with its standard error") {
  SECTION("constant cost: exact, no error") {
    rayprobe::sampling_timer<fake_clock> st(8);
    for (int i = 0; i < 800; ++i) st([] { fake_clock::t += 25; });
    const auto e = st.estimate();
    CHECK(e.sampled == 100);
    CHECK(e.seconds == Approx(800 * 25e-9));
    CHECK(e.std_error == Approx(0).margin(1e-15));
  }
  SECTION("varying cost: the truth lies within a few standard errors") {
    rayprobe::sampling_timer<fake_clock> st(16);
    std::uint64_t truth = 0, state = 12345;
    for (int i = 0; i < 16000; ++i) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      const std::uint64_t cost = 20 + (state >> 33) % 200;
      truth += cost;
      st([&] { fake_clock::t += cost; });
    }
    const auto e = st.estimate();
    CHECK(e.sampled == 1000);
    CHECK(e.std_error > 0);
    CHECK(std::fabs(e.seconds - static_cast<double>(truth) * 1e-9) < 4 * e.std_error);
    CHECK(e.relative_error() < 0.05);
  }
  CHECK_THROWS_AS(rayprobe::sampling_timer<fake_clock>(0), rayprobe::usage_error);
}
