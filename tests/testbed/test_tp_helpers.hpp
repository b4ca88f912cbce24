#pragma once
/// \file tests/testbed/test_tp_helpers.hpp
/// Helpers of the testing-procedure tests: toy scenes, and shooters that log or break the query
/// sequence a testing procedure issues.

#include <atomic>
#include <memory>
#include <stdexcept>
#include <vector>

#include <rayprobe/probe/recording.hpp>
#include <rayprobe/rsa/registry.hpp>
#include <rayprobe/rsa/shooter.hpp>
#include <rayprobe/scene/prepared.hpp>
#include <rayprobe/scene/scene.hpp>

namespace tp_check {

using rayprobe::scene::vec3;

/// An RSA built over a scene, with the prepared scene kept alive.
inline rayprobe::rsa::built_rsa build(const rayprobe::scene::scene& s, const char* spec = "bvh") {
  return rayprobe::rsa::build(spec, std::make_shared<const rayprobe::scene::prepared_scene>(s));
}

/// An axis-aligned square polygon in the plane z = `z`, half size h; normal +z or −z.
inline rayprobe::scene::polygon square_z(double z, double h, bool normal_up) {
  rayprobe::scene::polygon p;
  if (normal_up)
    p.vertices = {vec3(-h, -h, z), vec3(h, -h, z), vec3(h, h, z), vec3(-h, h, z)};
  else
    p.vertices = {vec3(-h, -h, z), vec3(-h, h, z), vec3(h, h, z), vec3(h, -h, z)};
  return p;
}

/// Forwards to another shooter and logs, per work unit, the key index and a fingerprint of each
/// query (kind, origin, direction, tmax). Each unit must be issued by one thread at a time.
class logging_shooter final : public rayprobe::rsa::shooter {
 public:
  logging_shooter(const rayprobe::rsa::shooter& inner, std::uint32_t units)
      : inner_(inner), log_(units) {}
  rayprobe::rsa::closest_hit closest(const rayprobe::rsa::ray& r, rayprobe::query_kind k,
                                     const rayprobe::query_key& key) const override {
    note(r, k, key);
    return inner_.closest(r, k, key);
  }
  std::uint32_t occluded(const rayprobe::rsa::ray& r, rayprobe::query_kind k,
                         const rayprobe::query_key& key) const override {
    note(r, k, key);
    return inner_.occluded(r, k, key);
  }
  std::string name() const override { return "log(" + inner_.name() + ")"; }
  /// The fingerprints of each unit in issue order.
  const std::vector<std::vector<std::uint32_t>>& log() const { return log_; }
  /// Keys that were out of range or out of order.
  std::uint64_t bad_keys() const { return bad_.load(); }

 private:
  void note(const rayprobe::rsa::ray& r, rayprobe::query_kind k,
            const rayprobe::query_key& key) const {
    if (key.unit >= log_.size() || key.index != log_[key.unit].size()) {
      ++bad_;
      return;
    }
    rayprobe::fingerprint f;
    f.add_int(static_cast<std::uint32_t>(k));
    for (int i = 0; i < 3; ++i) f.add(r.origin[i]).add(r.dir[i]);
    f.add(r.tmax);
    log_[key.unit].push_back(f.value());
  }
  const rayprobe::rsa::shooter& inner_;
  mutable std::vector<std::vector<std::uint32_t>> log_;
  mutable std::atomic<std::uint64_t> bad_{0};
};

/// A shooter that throws on the query with a given key, counting every query it was asked.
class throwing_shooter final : public rayprobe::rsa::shooter {
 public:
  throwing_shooter(const rayprobe::rsa::shooter& inner, rayprobe::query_key when)
      : inner_(inner), when_(when) {}
  rayprobe::rsa::closest_hit closest(const rayprobe::rsa::ray& r, rayprobe::query_kind k,
                                     const rayprobe::query_key& key) const override {
    check(key);
    return inner_.closest(r, k, key);
  }
  std::uint32_t occluded(const rayprobe::rsa::ray& r, rayprobe::query_kind k,
                         const rayprobe::query_key& key) const override {
    check(key);
    return inner_.occluded(r, k, key);
  }
  std::string name() const override { return "throwing"; }
  std::uint64_t asked() const { return asked_.load(); }

 private:
  void check(const rayprobe::query_key& key) const {
    ++asked_;
    if (key.unit == when_.unit && key.index == when_.index)
      RAYPROBE_THROW(rayprobe::divergence_error("rayprobe.test", "planted divergence"));
  }
  const rayprobe::rsa::shooter& inner_;
  rayprobe::query_key when_;
  mutable std::atomic<std::uint64_t> asked_{0};
};

}  // namespace tp_check
