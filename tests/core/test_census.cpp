#include <catch2/catch.hpp>
#include <rayprobe/probe/census.hpp>
#include <rayprobe/probe/counters.hpp>
#include <rayprobe/probe/hooks.hpp>

#include <thread>
#include <vector>

namespace {
struct node {
  int left = -1, right = -1;  // children, -1 for a leaf
  int refs = 0;
};
}  // namespace

TEST_CASE("census of a binary tree: NE = NG + 1") {
  // 0: (1, 2); 1: (3, 4); 2: leaf 0 refs; 3: leaf 2 refs; 4: leaf 5 refs
  std::vector<node> t{{1, 2, 0}, {3, 4, 0}, {-1, -1, 0}, {-1, -1, 2}, {-1, -1, 5}};
  const rayprobe::census c = rayprobe::census_of_tree(
      0, [&](int n) { return t[n].left < 0; },
      [&](int n, auto push) {
        push(t[n].left);
        push(t[n].right);
      },
      [&](int n) { return t[n].refs; });
  CHECK(c.NG == 2);
  CHECK(c.NE == 3);
  CHECK(c.NEE == 1);
  CHECK(c.NER == 7);
  CHECK(c.NE == c.NG + 1);
}

TEST_CASE("census by hand for a grid: NG = 0, one elementary node per voxel") {
  rayprobe::census c;
  const int refs[] = {0, 0, 3, 1, 0, 2, 0, 0};
  for (int r : refs) c.add_elementary(r);
  CHECK(c == rayprobe::census{0, 8, 5, 6});
}

TEST_CASE("dynamic census keeps the maximum each figure reached") {
  rayprobe::counts_since window;
  rayprobe::dynamic_census d;
  using rayprobe::step_kind;
  d.on_create(step_kind::elementary, 10);  // a root leaf with 10 refs
  // split it: delete the leaf, create a generic node and two leaves (6 + 6 refs, straddlers)
  d.on_delete(step_kind::elementary, 10);
  d.on_create(step_kind::generic);
  d.on_create(step_kind::elementary, 6);
  d.on_create(step_kind::elementary, 6);
  CHECK(d.current() == rayprobe::census{1, 2, 0, 12});
  // collapse back to one leaf with 10 refs
  d.on_delete(step_kind::elementary, 6);
  d.on_delete(step_kind::elementary, 6);
  d.on_delete(step_kind::generic);
  d.on_create(step_kind::elementary, 0);
  CHECK(d.current() == rayprobe::census{0, 1, 1, 0});
  CHECK(d.maxima() == rayprobe::census{1, 2, 1, 12});
  RAYPROBE_FLUSH();
  const auto c = window.elapsed();
  CHECK(c[rayprobe::counter::nodes_created] == 5);
  CHECK(c[rayprobe::counter::nodes_deleted] == 4);
}

TEST_CASE("dynamic census from several threads", "[threads]") {
  rayprobe::dynamic_census d;
  std::vector<std::thread> pool;
  for (int t = 0; t < 4; ++t)
    pool.emplace_back([&] {
      for (int i = 0; i < 1000; ++i) d.on_create(rayprobe::step_kind::elementary, 1);
    });
  for (auto& th : pool) th.join();
  CHECK(d.current() == rayprobe::census{0, 4000, 0, 4000});
  CHECK(d.maxima().NE == 4000);
}
