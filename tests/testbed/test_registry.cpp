// RSA specs (rsa/settings.hpp) and the registry (rsa/registry.hpp).

#include <catch2/catch.hpp>
#include <rayprobe/rsa/registry.hpp>

#include "rsa_check.hpp"

using namespace rayprobe;

TEST_CASE("settings: parse name and key=value pairs", "[settings]") {
  const rsa::settings a("bvh:ct=1,ci=2.5,leaf=8");
  CHECK(a.name() == "bvh");
  CHECK(a.spec() == "bvh:ct=1,ci=2.5,leaf=8");
  CHECK(a.keys() == std::vector<std::string>{"ct", "ci", "leaf"});
  CHECK(a.has("ci"));
  CHECK_FALSE(a.has("bins"));
  CHECK(a.get_double("ci", 1) == 2.5);
  CHECK(a.get_double("ct", 7) == 1.0);
  CHECK(a.get_int("leaf", 4) == 8);
  CHECK(a.get_int("bins", 16) == 16);
  CHECK_NOTHROW(a.check_unused());
  CHECK(a.canonical("bvh") == "bvh:ci=2.5,ct=1,leaf=8,bins=16");

  const rsa::settings b("naive");
  CHECK(b.name() == "naive");
  CHECK(b.keys().empty());
  CHECK(b.canonical("naive") == "naive");
  CHECK_NOTHROW(b.check_unused());

  const rsa::settings c(" grid : rule = woo , D=1 ");
  CHECK(c.name() == "grid");
  CHECK(c.get_choice("rule", {"regular", "woo", "klimaszewski"}, "regular") == "woo");
  CHECK(c.get_double("D", 2) == 1.0);
  CHECK(c.get_double("D", 2) == 1.0);  // reading twice is fine
  CHECK(c.canonical("grid") == "grid:rule=woo,D=1");

  const rsa::settings d("kdtree:ci=+3,ct=1e-1");
  CHECK(d.get_double("ci", 0) == 3.0);
  CHECK(d.get_double("ct", 0) == 0.1);
  CHECK(rsa::settings().name().empty());
  CHECK(rsa::settings().get_int("leaf", 5) == 5);
}

TEST_CASE("settings: errors name the spec and the bad key or value", "[settings]") {
  using Catch::Contains;
  CHECK_THROWS_AS(rsa::settings(""), parse_error);
  CHECK_THROWS_WITH(rsa::settings(":a=1"),
                    "[rayprobe.rsa] ':a=1': expected an RSA name before ':'");
  CHECK_THROWS_WITH(rsa::settings("bvh:"), Contains("expected key=value after ':'"));
  CHECK_THROWS_WITH(rsa::settings("bvh:ct"),
                    "[rayprobe.rsa] 'bvh:ct': expected key=value, got 'ct'");
  CHECK_THROWS_WITH(rsa::settings("bvh:ct=1,"), Contains("expected key=value, got ''"));
  CHECK_THROWS_WITH(rsa::settings("bvh:=1"), Contains("expected a key before '='"));
  CHECK_THROWS_WITH(rsa::settings("bvh:ct="), Contains("expected a value after 'ct='"));
  CHECK_THROWS_WITH(rsa::settings("bvh:ct=1,ct=2"), Contains("key 'ct' given twice"));

  const rsa::settings g("grid:rule=wo");
  CHECK_THROWS_WITH(g.get_choice("rule", {"regular", "woo", "klimaszewski"}, "regular"),
                    "[rayprobe.rsa] 'grid:rule=wo': unknown value 'wo' for rule (expected "
                    "regular, woo or klimaszewski)");
  const rsa::settings n("x:a=1x,b=nan,c=inf,d=2.5,e=99999999999,f=-3");
  CHECK_THROWS_WITH(n.get_double("a", 0), Contains("expected a number for a, got '1x'"));
  CHECK_THROWS_WITH(n.get_double("b", 0), Contains("expected a number for b, got 'nan'"));
  CHECK_THROWS_WITH(n.get_double("c", 0), Contains("expected a number for c, got 'inf'"));
  CHECK_THROWS_WITH(n.get_int("d", 0), Contains("expected an integer for d, got '2.5'"));
  CHECK_THROWS_WITH(n.get_int("e", 0), Contains("e is out of range, got 99999999999"));
  CHECK_THROWS_WITH(n.get_int("f", 0, 0, 10), Contains("f must be in [0, 10], got -3"));
  CHECK_THROWS_WITH(n.get_double("d", 0, 0, 1), Contains("d must be in [0, 1], got 2.5"));

  const rsa::settings u("bvh:ct=1,lef=3,x=2");
  (void)u.get_double("ct", 1);
  (void)u.get_int("leaf", 8);
  CHECK_THROWS_WITH(u.check_unused(),
                    "[rayprobe.rsa] 'bvh:ct=1,lef=3,x=2': unknown keys 'lef', 'x' for bvh (known: "
                    "ct, leaf)");
  CHECK_THROWS_WITH(rsa::settings("naive:x=1").check_unused(),
                    Contains("unknown key 'x' for naive (it takes no settings)"));
  CHECK_THROWS_WITH(g.fail("D must be > 0"), "[rayprobe.rsa] 'grid:rule=wo': D must be > 0");
}

TEST_CASE("registry: builds the known RSAs by spec, with census and build time", "[registry]") {
  const auto k = rsa::known();
  REQUIRE(k.size() >= 2);
  CHECK(k[0] == "naive");
  CHECK(k[1] == "bvh");
  const bool has_grid = std::find(k.begin(), k.end(), "grid") != k.end();
  const bool has_kdtree = std::find(k.begin(), k.end(), "kdtree") != k.end();
  CHECK(has_grid == static_cast<bool>(RAYPROBE_RSA_HAVE_GRID));
  CHECK(has_kdtree == static_cast<bool>(RAYPROBE_RSA_HAVE_KDTREE));

  const auto tc = rsa_check::spd_case("balls", 2);
  const auto rays = rsa_check::test_rays(tc, 100, 9);
  for (const std::string& name : k) {
    const rsa::built_rsa b = rsa::build(name, tc.prepared);
    INFO(b.name);
    CHECK(b.name.rfind(name, 0) == 0);
    CHECK(b.build_seconds >= 0);
    CHECK(b.build_seconds < 60);
    REQUIRE(b.counted);
    REQUIRE(b.timed);
    CHECK(b.counted->name() == b.name);
    CHECK(b.census.NER >= tc.prepared->size());
    if (name != "naive" && name != "bvh") continue;  // the others are checked by their own tests
    const auto res = rsa_check::check_against_naive(*tc.prepared, b, rays);
    INFO(res.summary());
    CHECK(res.ok());
  }
  const auto n = rsa::build("naive", tc.prepared);
  CHECK(n.name == "naive");
  CHECK(n.census == census{0, 1, 0, tc.prepared->size()});
  const auto b = rsa::build("bvh:leaf=2", tc.prepared);
  CHECK(b.name == "bvh:width=4,ct=0.5,ci=1,leaf=2,bins=16");
  CHECK(b.census.NE > b.census.NG + 1);  // 4-wide: up to three more leaves per inner node
  const auto b2 = rsa::build("bvh:leaf=2,width=2", tc.prepared);
  CHECK(b2.name == "bvh:width=2,ct=1,ci=1,leaf=2,bins=16");
  CHECK(b2.census.NE == b2.census.NG + 1);
}

TEST_CASE("registry: the counted shooter counts, the timed one does not", "[registry]") {
  const auto tc = rsa_check::spd_case("tetra", 2);
  const auto b = rsa::build("bvh", tc.prepared);
  scene::ray r;
  r.origin = tc.source.camera.from;
  r.dir = tc.source.camera.at - tc.source.camera.from;
  const counts_since before;
  const auto h1 = b.timed->closest(r, query_kind::primary, {});
  const counts none = before.elapsed();
  CHECK(none.queries() == 0);
  CHECK(none[counter::steps] == 0);
  const auto h2 = b.counted->closest(r, query_kind::primary, {});
  const counts one = before.elapsed();
  CHECK(one.issued(query_kind::primary) == 1);
  CHECK(one.hits(query_kind::primary) == (h2.found() ? 1u : 0u));
  CHECK(one[counter::steps] >= 1);
  CHECK(h1.id == h2.id);
}

TEST_CASE("registry: errors", "[registry]") {
  const auto tc = rsa_check::spd_case("tetra", 1);
  std::string list;
  for (const auto& n : rsa::known()) list += (list.empty() ? "" : ", ") + n;
  CHECK_THROWS_WITH(rsa::build("octree:x=1", tc.prepared),
                    "[rayprobe.rsa] 'octree:x=1': unknown RSA 'octree' (known: " + list + ")");
  CHECK_THROWS_AS(rsa::build("octree", tc.prepared), usage_error);
  CHECK_THROWS_AS(rsa::build("bvh", nullptr), usage_error);
  CHECK_THROWS_AS(rsa::build("bvh:", tc.prepared), parse_error);
  CHECK_THROWS_WITH(rsa::build("bvh:leaf=9,lef=2", tc.prepared),
                    Catch::Contains("unknown key 'lef' for bvh"));
  CHECK_THROWS_WITH(rsa::build("naive:leaf=2", tc.prepared),
                    Catch::Contains("unknown key 'leaf' for naive"));
}
