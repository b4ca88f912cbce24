#include <catch2/catch.hpp>
#include <rayprobe/probe/error.hpp>

TEST_CASE("errors carry an id, a position and a message") {
  const rayprobe::parse_error e("rayprobe.nff", "expected 3 numbers after 'from', found 2",
                                rayprobe::location{"scene.nff", 12, 7});
  CHECK(std::string(e.what()) ==
        "[rayprobe.nff] scene.nff:12:7: expected 3 numbers after 'from', found 2");
  CHECK(e.id() == "rayprobe.nff");
  CHECK(e.where().line == 12);
  CHECK(e.message() == "expected 3 numbers after 'from', found 2");
  CHECK(std::string(rayprobe::error("rayprobe.x", "plain").what()) == "[rayprobe.x] plain");
  CHECK(std::string(rayprobe::format_error("rayprobe.replay", "bad checksum",
                                           rayprobe::location::at_offset("r.rec", 4096))
                        .what()) == "[rayprobe.replay] r.rec@4096: bad checksum");
  CHECK(rayprobe::location{"f", 3, 0}.str() == "f:3");
}

TEST_CASE("RAYPROBE_THROW throws the given type") {
  CHECK_THROWS_AS(RAYPROBE_THROW(rayprobe::io_error("rayprobe.io", "cannot open x")),
                  rayprobe::io_error);
  try {
    RAYPROBE_THROW(
        rayprobe::divergence_error("rayprobe.replay", "query 5: expected ray hash 1, found 2"));
  } catch (const rayprobe::error& e) {
    CHECK(e.id() == "rayprobe.replay");
  }
}
