// The one reader of "name[:size]" for SPD scenes, and the catalogue's largest sizes.
#include <catch2/catch.hpp>

#include <string>

#include <rayprobe/scene/spd/spd.hpp>

namespace spd = rayprobe::scene::spd;

TEST_CASE("scene/spd: name[:size] reads the paper's size or the given one", "[spd]") {
  const spd::sized_name a = spd::parse_sized_name("teapot");
  CHECK(std::string(a.scene->name) == "teapot");
  CHECK(a.size == 12);
  CHECK(a.text() == "teapot:12");
  const spd::sized_name b = spd::parse_sized_name("balls:2");
  CHECK(std::string(b.scene->name) == "balls");
  CHECK(b.size == 2);
  CHECK(spd::generate(b).objects.size() == spd::generate("balls", 2).objects.size());
}

TEST_CASE("scene/spd: a bad name[:size] is refused, naming the text", "[spd]") {
  CHECK_THROWS_WITH(spd::parse_sized_name("ball:2", "bench"),
                    Catch::Contains("[bench]") &&
                        Catch::Contains("unknown SPD scene 'ball' in 'ball:2'") &&
                        Catch::Contains("valid scenes are balls, gears"));
  for (const char* bad :
       {"balls:", "balls:0", "balls:-1", "balls:2x", "balls:8", "balls: 2", "balls:99999999999"})
    CHECK_THROWS_WITH(
        spd::parse_sized_name(bad),
        Catch::Contains(std::string("of '") + bad + "' is not a whole number from 1 to 7"));
}

TEST_CASE("scene/spd: each entry's largest size is the one its generator accepts", "[spd]") {
  for (const spd::entry& e : spd::catalogue()) {
    INFO(e.name);
    // One past the largest is refused before anything is generated; the largest itself is
    // accepted by the name reader (generating it would take seconds for some scenes).
    CHECK_THROWS_WITH(e.make(e.max_size + 1),
                      Catch::Contains("out of range") &&
                          Catch::Contains("valid sizes are 1 to " + std::to_string(e.max_size)));
    CHECK(spd::parse_sized_name(std::string(e.name) + ":" + std::to_string(e.max_size)).size ==
          e.max_size);
  }
}
