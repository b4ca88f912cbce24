#pragma once
/// \file tp/shared_ideal.hpp
/// The ideal RSA of one scene and testing procedure, shared by the experiments of every RSA
/// measured on it. The ideal RSA does not depend on the RSA being measured, so neither may its
/// measurement: every replay of the scene runs on this object's own thread, one at a time, over
/// the same prepared objects, re-timing its tests in the same memory, and replays one recording
/// wherever the RSAs' recordings are identical. Without it, each experiment's replays ran on that
/// experiment's thread, over its recording and its freshly allocated buffers, and their times
/// carried where those happened to lie: with the RSAs' experiments on threads of their own, one
/// RSA's TMIN_RSA came out systematically higher than another's on the same tests.

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "../probe/recording.hpp"
#include "../rsa/ideal.hpp"
#include "../scene/prepared.hpp"

namespace rayprobe::tp {

class shared_ideal {
 public:
  /// `own_thread`: replays run on a thread of this object's (for experiments that run on
  /// threads of their own); false: on the calling thread, one at a time (a lone experiment).
  explicit shared_ideal(std::shared_ptr<const scene::prepared_scene> scene, bool own_thread = true)
      : scene_(std::move(scene)) {
    if (own_thread) worker_ = std::thread([this] { loop(); });
  }
  ~shared_ideal() {
    if (!worker_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(m_);
      quit_ = true;
    }
    cv_.notify_all();
    worker_.join();
  }
  shared_ideal(const shared_ideal&) = delete;
  shared_ideal& operator=(const shared_ideal&) = delete;

  /// The scene's prepared objects, which every replay tests.
  const std::shared_ptr<const scene::prepared_scene>& scene() const { return scene_; }

  /// Runs fn on the ideal RSA's thread (or the caller's, without one) and waits for it; callers
  /// are served one at a time, and an exception of fn reaches its caller.
  void run(const std::function<void()>& fn) {
    std::lock_guard<std::mutex> one(serial_);
    if (!worker_.joinable()) return fn();
    std::unique_lock<std::mutex> lock(m_);
    task_ = &fn;
    failure_ = nullptr;
    cv_.notify_all();
    cv_.wait(lock, [&] { return task_ == nullptr; });
    if (failure_) std::rethrow_exception(failure_);
  }

  /// The recording to replay for one just made: an identical one adopted before (the same
  /// scene, TP and, unit by unit, the same ids and fingerprints, without payloads), or this one.
  /// `shared` tells which.
  std::shared_ptr<const recording> adopt(std::shared_ptr<const recording> rec,
                                         bool* shared = nullptr) {
    std::lock_guard<std::mutex> lock(m_);
    if (shared) *shared = false;
    if (rec->info().payload_bytes) return rec;  // recorded hits are the RSA's own: not shared
    for (const auto& r : recordings_)
      if (same(*r, *rec)) {
        if (shared) *shared = true;
        return r;
      }
    recordings_.push_back(rec);
    return rec;
  }

  /// Where the batch estimator keeps the replayed tests; only for code run by run().
  rsa::replay_shooter::kept_storage& kept() { return kept_; }

 private:
  static bool same(const recording& a, const recording& b) {
    const recording_info &x = a.info(), &y = b.info();
    if (x.scene != y.scene || x.scene_fingerprint != y.scene_fingerprint || x.tp != y.tp ||
        x.payload_bytes != y.payload_bytes || a.units() != b.units())
      return false;
    for (std::uint32_t u = 0; u < a.units(); ++u) {
      const auto &p = a.unit(u), &q = b.unit(u);
      if (p.size() != q.size()) return false;
      for (std::size_t i = 0; i < p.size(); ++i)
        if (p[i].id != q[i].id || p[i].fingerprint != q[i].fingerprint) return false;
    }
    return true;
  }
  void loop() {
    std::unique_lock<std::mutex> lock(m_);
    for (;;) {
      cv_.wait(lock, [&] { return quit_ || task_ != nullptr; });
      if (task_ == nullptr) return;  // quit with nothing to do
      const std::function<void()>* t = task_;
      lock.unlock();
      std::exception_ptr e;
      try {
        (*t)();
      } catch (...) {
        e = std::current_exception();
      }
      lock.lock();
      failure_ = e;
      task_ = nullptr;
      cv_.notify_all();
    }
  }

  std::shared_ptr<const scene::prepared_scene> scene_;
  std::vector<std::shared_ptr<const recording>> recordings_;
  rsa::replay_shooter::kept_storage kept_;
  std::mutex serial_;  ///< one run() at a time
  std::mutex m_;
  std::condition_variable cv_;
  const std::function<void()>* task_ = nullptr;
  std::exception_ptr failure_;
  bool quit_ = false;
  std::thread worker_;  ///< last: started once the rest exists (none: replays on the caller's)
};

}  // namespace rayprobe::tp
