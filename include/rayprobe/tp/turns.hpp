#pragma once
/// \file tp/turns.hpp
/// Experiments that take turns: each of n experiments runs on a thread of its own, but only the one
/// whose turn it is runs. Round 0 is each experiment's build and counted run; round r + 1 its
/// repeat r (timed run, replay, T_IT). Turns go round the experiments in order, so a slow spell of
/// a shared machine falls on the repeats of all of them alike instead of on one experiment.

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <vector>

namespace rayprobe::tp {

class turns {
 public:
  explicit turns(std::size_t n) : n_(n), state_(n) {}

  /// Experiment j gives up the turn it holds (if any, from an earlier round) and waits for its
  /// turn in `round`; a second call for the round it holds returns at once.
  void take(std::size_t j, int round) {
    std::unique_lock<std::mutex> lock(m_);
    state& e = state_[j];
    if (e.held && e.round == round) return;
    if (e.held) release_locked(j);
    const std::size_t slot = static_cast<std::size_t>(round) * n_ + j;
    cv_.wait(lock, [&] { return slot_ >= slot; });
    e.held = true;
    e.round = round;
    e.since = std::chrono::steady_clock::now();
  }

  /// Experiment j is done (or failed): it gives up its turn and its later turns are skipped.
  void finish(std::size_t j) {
    std::lock_guard<std::mutex> lock(m_);
    state_[j].done = true;
    if (state_[j].held)
      release_locked(j);
    else if (slot_ % n_ == j)
      advance_locked();  // its turn had come without its taking it
  }

  /// Seconds experiment j held its turns.
  double seconds(std::size_t j) const {
    std::lock_guard<std::mutex> lock(m_);
    return state_[j].seconds;
  }

 private:
  struct state {
    bool held = false, done = false;
    int round = -1;
    std::chrono::steady_clock::time_point since;
    double seconds = 0;
  };
  void release_locked(std::size_t j) {
    state& e = state_[j];
    e.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - e.since).count();
    e.held = false;
    advance_locked();
  }
  // The next slot, past those of finished experiments (while any is left).
  void advance_locked() {
    bool left = false;
    for (const state& e : state_) left = left || !e.done;
    ++slot_;
    while (left && state_[slot_ % n_].done) ++slot_;
    cv_.notify_all();
  }

  std::size_t n_;
  std::vector<state> state_;
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::size_t slot_ = 0;  ///< round * n + experiment of the current turn
};

}  // namespace rayprobe::tp
