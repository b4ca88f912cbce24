// The turns of the experiments of several RSAs on one scene (tp/turns.hpp).

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include <rayprobe/tp/turns.hpp>

namespace {

// Runs n experiments on threads of their own: experiment j takes round 0, then `rounds[j]`
// repeats, and logs (j, round) while it holds each turn; `running` counts those at work.
std::vector<std::pair<int, int>> run_turns(const std::vector<int>& rounds, int& most_at_once) {
  const std::size_t n = rounds.size();
  rayprobe::tp::turns order(n);
  std::mutex m;
  std::vector<std::pair<int, int>> log;
  int running = 0;
  most_at_once = 0;
  auto work = [&](std::size_t j, int r) {
    {
      std::lock_guard<std::mutex> lock(m);
      log.emplace_back(static_cast<int>(j), r);
      most_at_once = std::max(most_at_once, ++running);
    }
    std::this_thread::yield();
    std::lock_guard<std::mutex> lock(m);
    --running;
  };
  std::vector<std::thread> threads;
  for (std::size_t j = 0; j < n; ++j)
    threads.emplace_back([&, j] {
      order.take(j, 0);
      order.take(j, 0);  // the round it holds: no second turn
      work(j, 0);
      for (int r = 1; r <= rounds[j]; ++r) {
        order.take(j, r);
        work(j, r);
      }
      order.finish(j);
    });
  for (auto& t : threads) t.join();
  return log;
}

}  // namespace

TEST_CASE("turns: experiments run one at a time, one repeat each in order", "[threads]") {
  int most = 0;
  const auto log = run_turns({2, 2, 2}, most);
  const std::vector<std::pair<int, int>> want = {{0, 0}, {1, 0}, {2, 0}, {0, 1}, {1, 1},
                                                 {2, 1}, {0, 2}, {1, 2}, {2, 2}};
  CHECK(log == want);
  CHECK(most == 1);
}

TEST_CASE("turns: an experiment that finishes early (or fails) gives up its later turns",
          "[threads]") {
  int most = 0;
  const auto log = run_turns({1, 3, 0}, most);
  const std::vector<std::pair<int, int>> want = {{0, 0}, {1, 0}, {2, 0}, {0, 1},
                                                 {1, 1}, {1, 2}, {1, 3}};
  CHECK(log == want);
  CHECK(most == 1);
}

TEST_CASE("turns: a held turn's seconds are counted") {
  rayprobe::tp::turns order(1);
  order.take(0, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  order.finish(0);
  CHECK(order.seconds(0) >= 0.004);
}
