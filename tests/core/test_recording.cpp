#include <catch2/catch.hpp>
#include <limits>
#include <rayprobe/method/recording_file.hpp>
#include <rayprobe/probe/recording.hpp>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <thread>
#include <vector>

using rayprobe::query_key;
using rayprobe::record;

namespace {

rayprobe::recording_info info() { return {"tetra:2", 0x1234abcdull, "spd:512,depth=5", 0}; }

// A deterministic "renderer": unit u issues 10 + u % 7 queries; query i of unit u hits object
// (u * 31 + i) % 50 unless (u + i) % 5 == 0. Its fingerprint comes from a made-up ray.
std::uint32_t fp_of(std::uint32_t u, std::uint32_t i) {
  return rayprobe::fingerprint().add(u * 0.5).add(i * 0.25).add(-1.0).add_int(i % 5).value();
}
std::int32_t id_of(std::uint32_t u, std::uint32_t i) {
  return (u + i) % 5 == 0 ? rayprobe::no_id : static_cast<std::int32_t>((u * 31 + i) % 50);
}
std::uint32_t queries_in(std::uint32_t u) { return 10 + u % 7; }

rayprobe::recording record_with(unsigned threads, std::uint32_t units) {
  rayprobe::recording rec(info(), units);
  std::atomic<std::uint32_t> next{0};
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t)
    pool.emplace_back([&] {
      for (std::uint32_t u; (u = next.fetch_add(1)) < units;)
        for (std::uint32_t i = 0; i < queries_in(u); ++i)
          rec.append({u, i}, {id_of(u, i), fp_of(u, i)});
    });
  for (auto& th : pool) th.join();
  return rec;
}

std::vector<unsigned char> slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}
void spit(const std::string& p, const std::vector<unsigned char>& b) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

}  // namespace

TEST_CASE("fingerprints: float quantisation, signed zero, order") {
  using rayprobe::fingerprint;
  CHECK(fingerprint().add(1.0).value() == fingerprint().add(1.0 + 1e-12).value());
  CHECK(fingerprint().add(0.0).value() == fingerprint().add(-0.0).value());
  CHECK(fingerprint().add(1.0).add(2.0).value() != fingerprint().add(2.0).add(1.0).value());
  CHECK(fingerprint().add(1.0).add_int(2).value() != fingerprint().add(1.0).add_int(3).value());
  // A pair is two numbers, converted at once: the same value, and the same bits as the portable
  // conversion, on ordinary, signed-zero, subnormal, huge (to infinity) and NaN inputs.
  const double values[] = {0.0,
                           -0.0,
                           1.0,
                           -2.5,
                           1e-40,
                           -1e-310,
                           3.4e38,
                           1e300,
                           -1e300,
                           std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::quiet_NaN(),
                           0.1,
                           123456.789,
                           -7e-8};
  for (const double a : values)
    for (const double b : values) {
      CAPTURE(a, b);
      CHECK(rayprobe::hash::float_pair_bits(a, b) ==
            rayprobe::hash::float_pair_bits_portable(a, b));
      CHECK(fingerprint().add(a, b).add_int(1).value() ==
            fingerprint().add(a).add(b).add_int(1).value());
    }
  CHECK(rayprobe::hash::float_pair_bits(-0.0, 0.0) == 0);
  // Eight at once: the same value as one by one, from the first word and from a later one.
  for (std::size_t i = 0; i < std::size(values); ++i) {
    double eight[8];
    for (std::size_t j = 0; j < 8; ++j) eight[j] = values[(i + 3 * j) % std::size(values)];
    CAPTURE(i);
    fingerprint one;
    for (double x : eight) one.add(x);
    CHECK(fingerprint().add8(eight).add_int(2).value() == one.add_int(2).value());
    fingerprint later, later_one;
    later.add_int(5).add8(eight);
    later_one.add_int(5);
    for (double x : eight) later_one.add(x);
    CHECK(later.value() == later_one.value());
  }
}

TEST_CASE(
    "a recording's digest: equal for equal records, changed by an id, a fingerprint or a unit "
    "boundary",
    "[threads]") {
  const rayprobe::recording a = record_with(1, 9), b = record_with(2, 9);
  CHECK(a.digest() == b.digest());  // another thread count, the same records
  auto with = [](std::uint32_t u0, std::vector<rayprobe::record> r0,
                 std::vector<rayprobe::record> r1) {
    rayprobe::recording r(info(), 2);
    for (std::uint32_t i = 0; i < r0.size(); ++i) r.append({u0, i}, r0[i]);
    for (std::uint32_t i = 0; i < r1.size(); ++i) r.append({1 - u0, i}, r1[i]);
    return r.digest();
  };
  const std::uint64_t base = with(0, {{1, 10}, {2, 20}}, {{3, 30}});
  CHECK(with(0, {{1, 10}, {2, 20}}, {{3, 30}}) == base);
  CHECK(with(0, {{1, 10}, {5, 20}}, {{3, 30}}) != base);  // an id
  CHECK(with(0, {{1, 10}, {2, 21}}, {{3, 30}}) != base);  // a fingerprint
  CHECK(with(0, {{1, 10}}, {{2, 20}, {3, 30}}) != base);  // a record moved to the next unit
  CHECK(with(0, {{1, 10}, {rayprobe::no_id, 20}}, {{3, 30}}) != base);  // a hit become a miss
}

TEST_CASE("fingerprints: a query changed in any one value always changes its fingerprint") {
  // Every step is a bijection of the state for a given word, so two queries that differ in one
  // quantised value never share a fingerprint.
  std::uint32_t seed = 12345;
  auto next = [&] { return seed = seed * 1664525u + 1013904223u; };
  int changed = 0, tried = 0;
  for (int q = 0; q < 200; ++q) {
    float v[8];
    for (float& x : v) x = static_cast<float>(next() % 20000) * 0.01f - 100.0f;
    auto fp = [](const float* w) {
      rayprobe::fingerprint f;
      for (int i = 0; i < 8; ++i) f.add(w[i]);
      return f.add_int(3).value();
    };
    const std::uint32_t base = fp(v);
    for (int i = 0; i < 8; ++i)
      for (int bit = 0; bit < 31; ++bit) {  // bit 31 of +/-0 would be folded: skip the sign
        float w[8];
        std::memcpy(w, v, sizeof w);
        std::uint32_t b;
        std::memcpy(&b, &w[i], 4);
        b ^= 1u << bit;
        std::memcpy(&w[i], &b, 4);
        if (std::isnan(w[i])) continue;
        ++tried;
        changed += fp(w) != base;
      }
  }
  CHECK(tried > 40000);
  CHECK(changed == tried);
}

TEST_CASE("a parallel recording replays with another thread count", "[threads]") {
  const std::uint32_t units = 64;
  const auto rec = record_with(4, units);
  CHECK(rec.queries() == [&] {
    std::uint64_t n = 0;
    for (std::uint32_t u = 0; u < units; ++u) n += queries_in(u);
    return n;
  }());
  const auto rec1 = record_with(1, units);
  for (std::uint32_t u = 0; u < units; ++u) {
    REQUIRE(rec.unit(u).size() == rec1.unit(u).size());
    for (std::size_t i = 0; i < rec.unit(u).size(); ++i) {
      CHECK(rec.unit(u)[i].id == rec1.unit(u)[i].id);
      CHECK(rec.unit(u)[i].fingerprint == rec1.unit(u)[i].fingerprint);
    }
  }
  // replay on 2 threads, units handed out in reverse order
  rayprobe::replayer rp(rec);
  std::atomic<int> next{static_cast<int>(units) - 1};
  std::atomic<std::uint64_t> wrong{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < 2; ++t)
    pool.emplace_back([&] {
      for (int u; (u = next.fetch_sub(1)) >= 0;)
        for (std::uint32_t i = 0; i < queries_in(static_cast<std::uint32_t>(u)); ++i)
          wrong += rp.next({static_cast<std::uint32_t>(u), i},
                           fp_of(static_cast<std::uint32_t>(u), i)) !=
                   id_of(static_cast<std::uint32_t>(u), i);
    });
  for (auto& th : pool) th.join();
  CHECK(wrong == 0);
  CHECK(rp.mismatches() == 0);
  CHECK_NOTHROW(rp.finish());
}

TEST_CASE("replay detects a divergent run", "[threads]") {
  const auto rec = record_with(1, 4);
  SECTION("strict: stops at the first mismatch, naming unit and query") {
    rayprobe::replayer rp(rec);
    CHECK(rp.next({0, 0}, fp_of(0, 0)) == id_of(0, 0));
    CHECK_THROWS_WITH(rp.next({0, 1}, fp_of(0, 2)),
                      Catch::Contains("[rayprobe.replay] unit 0, query 1: recorded fingerprint") &&
                          Catch::Contains("the query differs from the recorded one"));
  }
  SECTION("checking: counts mismatches and goes on") {
    rayprobe::replayer rp(rec, rayprobe::replay_mode::checking);
    for (std::uint32_t i = 0; i < queries_in(1); ++i)
      rp.next({1, i}, i % 3 == 0 ? 0u : fp_of(1, i));
    CHECK(rp.mismatches() == (queries_in(1) + 2) / 3);
  }
  SECTION("a query out of order, beyond the recording, or a unit not recorded") {
    rayprobe::replayer rp(rec);
    CHECK_THROWS_WITH(rp.next({2, 3}, fp_of(2, 3)),
                      Catch::Contains("asked out of order (next is 0)"));
    CHECK_THROWS_WITH(rp.next({9, 0}, 0), Catch::Contains("unit 9 was not recorded"));
    for (std::uint32_t i = 0; i < queries_in(3); ++i) rp.next({3, i}, fp_of(3, i));
    CHECK_THROWS_WITH(rp.next({3, queries_in(3)}, 0), Catch::Contains("were recorded"));
  }
  SECTION("a run that ends early") {
    rayprobe::replayer rp(rec);
    rp.next({0, 0}, fp_of(0, 0));
    CHECK_THROWS_WITH(rp.finish(), Catch::Contains("unit 0: 10 queries recorded, 1 replayed"));
  }
  SECTION("recording out of order is refused") {
    rayprobe::recording r(info(), 1);
    CHECK_THROWS_AS(r.append({0, 1}, {0, 0}), rayprobe::usage_error);
    CHECK_THROWS_AS(r.append({1, 0}, {0, 0}), rayprobe::usage_error);
  }
}

TEST_CASE("recording files: round trip, 8 bytes per query plus framing", "[threads]") {
  const std::string path = std::string(RAYPROBE_TEST_OUT) + "/rec_roundtrip.rec";
  const auto rec = record_with(2, 16);
  rayprobe::write_recording(rec, path);
  const auto bytes = slurp(path);
  CHECK(bytes.size() <= rec.queries() * 8 + 16 * (16 + 8) +
                            200);  // records + block header and index entry per unit + header
  const auto back = rayprobe::read_recording(path, info());
  REQUIRE(back.units() == rec.units());
  CHECK(back.queries() == rec.queries());
  for (std::uint32_t u = 0; u < rec.units(); ++u)
    for (std::size_t i = 0; i < rec.unit(u).size(); ++i) {
      CHECK(back.unit(u)[i].id == rec.unit(u)[i].id);
      CHECK(back.unit(u)[i].fingerprint == rec.unit(u)[i].fingerprint);
    }
  // with a payload
  auto pinfo = info();
  pinfo.payload_bytes = 3;
  rayprobe::recording p(pinfo, 1);
  const unsigned char a[3] = {1, 2, 3}, b[3] = {7, 8, 9};
  p.append({0, 0}, {4, 5}, a);
  p.append({0, 1}, {-1, 6}, b);
  rayprobe::write_recording(p, path);
  const auto pb = rayprobe::read_recording(path, pinfo);
  rayprobe::replayer rp(pb);
  CHECK(rp.next({0, 0}, 5) == 4);
  CHECK(rp.payload({0, 0})[2] == 3);
  CHECK(rp.next({0, 1}, 6) == -1);
  CHECK(rp.payload({0, 1})[0] == 7);
}

TEST_CASE("hostile recording files are refused, never replayed", "[threads]") {
  const std::string path = std::string(RAYPROBE_TEST_OUT) + "/rec_hostile.rec";
  const std::string bad = std::string(RAYPROBE_TEST_OUT) + "/rec_hostile_bad.rec";
  rayprobe::write_recording(record_with(1, 3), path);
  const auto good = slurp(path);

  SECTION("truncated at every byte") {
    for (std::size_t n = 0; n < good.size(); ++n) {
      spit(bad,
           std::vector<unsigned char>(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n)));
      CHECK_THROWS_AS(rayprobe::read_recording(bad, info()), rayprobe::format_error);
    }
  }
  SECTION("every single bit flipped") {
    for (std::size_t i = 0; i < good.size(); ++i)
      for (int bit = 0; bit < 8; ++bit) {
        auto b = good;
        b[i] ^= static_cast<unsigned char>(1u << bit);
        spit(bad, b);
        bool refused = false;
        try {
          rayprobe::read_recording(bad, info());
        } catch (const rayprobe::format_error&) {
          refused = true;
        }
        if (!refused) FAIL_CHECK("bit " << bit << " of byte " << i << " flipped went unnoticed");
      }
  }
  SECTION("another scene, another TP, another version, not a recording, missing file") {
    auto other = info();
    other.scene = "tetra:3";
    CHECK_THROWS_WITH(rayprobe::read_recording(path, other),
                      Catch::Contains("recorded on scene 'tetra:2'") &&
                          Catch::Contains("this run is on scene 'tetra:3'"));
    other = info();
    other.scene_fingerprint ^= 1;
    CHECK_THROWS_AS(rayprobe::read_recording(path, other), rayprobe::format_error);
    other = info();
    other.tp = "primary:512";
    CHECK_THROWS_WITH(rayprobe::read_recording(path, other),
                      Catch::Contains("recorded with testing procedure"));
    auto old = good;
    old[8] = 0;  // version 0 (the header checksum would also fail; the version is reported first)
    spit(bad, old);
    CHECK_THROWS_WITH(rayprobe::read_recording(bad, info()),
                      Catch::Contains("format version 0, this build reads version 4"));
    spit(bad, std::vector<unsigned char>{'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd'});
    CHECK_THROWS_WITH(rayprobe::read_recording(bad, info()),
                      Catch::Contains("not a rayprobe recording"));
    CHECK_THROWS_AS(
        rayprobe::read_recording(std::string(RAYPROBE_TEST_OUT) + "/no/such.rec", info()),
        rayprobe::io_error);
  }
  SECTION("errors name the file and the offset") {
    auto b = good;
    b[good.size() - 30] ^= 0x40;
    spit(bad, b);
    try {
      rayprobe::read_recording(bad, info());
      FAIL("accepted");
    } catch (const rayprobe::format_error& e) {
      CHECK(std::string(e.what()).find(bad + "@") != std::string::npos);
    }
  }
}

TEST_CASE("a replay streams a recording file unit by unit, holding one unit per thread",
          "[threads]") {
  const std::string path = std::string(RAYPROBE_TEST_OUT) + "/rec_stream.rec";
  const auto rec = record_with(3, 12);
  rayprobe::write_recording(rec, path);
  rayprobe::recording_reader file(path);
  file.expect(info());
  for (std::uint32_t u = 0; u < rec.units(); ++u) CHECK(file.unit_size(u) == rec.unit(u).size());
  {
    rayprobe::replayer rp(file);
    for (std::uint32_t u = 0; u < rec.units(); ++u)
      for (std::uint32_t i = 0; i < rec.unit(u).size(); ++i)
        CHECK(rp.next({u, i}, rec.unit(u)[i].fingerprint) == rec.unit(u)[i].id);
    rp.finish();
    CHECK(rp.units_loaded() == rec.units());
    CHECK(rp.most_units_held() == 1);  // each finished unit freed when the next one is read
    CHECK(rp.load_seconds() >= 0);
  }
  {  // two threads, each replaying every other unit
    rayprobe::replayer rp(file);
    std::atomic<int> wrong{0};
    auto work = [&](std::uint32_t first) {
      for (std::uint32_t u = first; u < rec.units(); u += 2)
        for (std::uint32_t i = 0; i < rec.unit(u).size(); ++i)
          wrong += rp.next({u, i}, rec.unit(u)[i].fingerprint) != rec.unit(u)[i].id;
    };
    std::thread a(work, 0), b(work, 1);
    a.join();
    b.join();
    rp.finish();
    CHECK(wrong == 0);
    CHECK(rp.most_units_held() <=
          2);  // one per thread: a thread frees its finished unit when it reads the next
  }
  {  // an incomplete streamed replay is reported with the recorded count, read from the block
    rayprobe::replayer rp(file);
    (void)rp.next({0, 0}, rec.unit(0)[0].fingerprint);
    CHECK_THROWS_WITH(rp.finish(), Catch::Contains("unit 0: " + std::to_string(rec.unit(0).size()) +
                                                   " queries recorded, 1 replayed"));
  }
  {  // a corrupted block is refused when the replay reaches it
    auto bytes = slurp(path);
    bytes[bytes.size() / 2] ^= 0x10;
    const std::string bad = std::string(RAYPROBE_TEST_OUT) + "/rec_stream_bad.rec";
    spit(bad, bytes);
    rayprobe::recording_reader f(bad);
    rayprobe::replayer rp(f);
    CHECK_THROWS_AS(
        [&] {
          for (std::uint32_t u = 0; u < rec.units(); ++u)
            for (std::uint32_t i = 0; i < rec.unit(u).size(); ++i)
              (void)rp.next({u, i}, rec.unit(u)[i].fingerprint);
        }(),
        rayprobe::format_error);
  }
}
