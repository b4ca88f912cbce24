#include <catch2/catch.hpp>
#include <rayprobe/probe/counters.hpp>

int hooks_tu_on(int n, bool* compiled_on);
int hooks_tu_off(int n, bool* compiled_on);

using rayprobe::counter;
using rayprobe::query_kind;

TEST_CASE("hooks compiled in count exactly what the traversal did") {
  rayprobe::counts_since window;
  bool on = false;
  const int evaluated = hooks_tu_on(10, &on);
  const rayprobe::counts c = window.elapsed();
  REQUIRE(on);
  CHECK(evaluated == 10);
  CHECK(c.issued(query_kind::primary) == 10);
  CHECK(c.hits(query_kind::primary) == 10);
  CHECK(c.issued(query_kind::shadow) == 10);
  CHECK(c.hits(query_kind::shadow) == 5);  // even i succeed
  CHECK(c[counter::steps] == 30);
  CHECK(c[counter::elementary_steps] == 20);
  CHECK(c[counter::empty_steps] == 10);
  CHECK(c[counter::tests] == 40);  // 3 hooked + 1 decorated per iteration
  CHECK(c[counter::successes] == 15);
  CHECK(c[counter::nodes_created] == 1);
  CHECK(c[counter::nodes_deleted] == 1);
}

TEST_CASE("hooks compiled out record nothing and do not evaluate their arguments") {
  rayprobe::counts_since window;
  bool on = true;
  const int evaluated = hooks_tu_off(10, &on);
  const rayprobe::counts c = window.elapsed();
  REQUIRE_FALSE(on);
  CHECK(evaluated == 0);
  CHECK(c == rayprobe::counts{});
}
