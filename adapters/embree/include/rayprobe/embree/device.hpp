#pragma once
/// \file embree/device.hpp
/// An Embree device whose errors reach the caller as rayprobe errors: the device's error callback
/// keeps the last message, and check() after each Embree call throws it as
/// rayprobe::error("rayprobe.embree", ...).

#include <cstddef>
#include <memory>
#include <mutex>
#include <string>

#include <embree3/rtcore.h>

#include <rayprobe/probe/error.hpp>

namespace rayprobe::embree {

/// Name of an Embree error code, e.g. "RTC_ERROR_INVALID_ARGUMENT".
inline const char* error_name(RTCError e) {
  switch (e) {
    case RTC_ERROR_NONE:
      return "RTC_ERROR_NONE";
    case RTC_ERROR_UNKNOWN:
      return "RTC_ERROR_UNKNOWN";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "RTC_ERROR_INVALID_ARGUMENT";
    case RTC_ERROR_INVALID_OPERATION:
      return "RTC_ERROR_INVALID_OPERATION";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "RTC_ERROR_OUT_OF_MEMORY";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "RTC_ERROR_UNSUPPORTED_CPU";
    case RTC_ERROR_CANCELLED:
      return "RTC_ERROR_CANCELLED";
  }
  return "RTC_ERROR_?";
}

/// An Embree device (shared by the scenes and BVHs made on it), with its errors as exceptions.
class device {
 public:
  /// Creates a device with Embree's configuration string (e.g. "threads=1"; "" for the
  /// defaults); a configuration Embree rejects is a rayprobe::error.
  explicit device(const std::string& config = "") : state_(std::make_shared<state>()) {
    RTCDevice d = rtcNewDevice(config.c_str());
    if (!d) {
      // No device, so no error callback: only the code is known.
      RAYPROBE_THROW(rayprobe::error(
          "rayprobe.embree",
          "rtcNewDevice(\"" + config + "\") failed: " + error_name(rtcGetDeviceError(nullptr))));
    }
    state_->handle = d;
    rtcSetDeviceErrorFunction(d, &on_error, state_.get());
    check("rtcNewDevice(\"" + config + "\")");
  }

  /// The Embree handle.
  RTCDevice get() const { return state_->handle; }

  /// Throws rayprobe::error("rayprobe.embree", ...) when Embree reported an error since the last
  /// check; `what` names the call.
  void check(const std::string& what) const {
    const RTCError e = rtcGetDeviceError(state_->handle);
    std::string msg;
    {
      std::lock_guard<std::mutex> lock(state_->m);
      msg.swap(state_->message);
    }
    if (e == RTC_ERROR_NONE && msg.empty()) return;
    RAYPROBE_THROW(rayprobe::error(
        "rayprobe.embree", what + " failed: " + error_name(e) + (msg.empty() ? "" : ": " + msg)));
  }

 private:
  struct state {
    RTCDevice handle = nullptr;
    std::mutex m;
    std::string message;
    ~state() {
      if (handle) rtcReleaseDevice(handle);
    }
  };
  static void on_error(void* user, RTCError code, const char* str) {
    auto* s = static_cast<state*>(user);
    std::lock_guard<std::mutex> lock(s->m);
    s->message = str && *str ? std::string(str) : std::string(error_name(code));
  }
  std::shared_ptr<state> state_;
};

/// An owned Embree handle released by `Release` (RTCScene, RTCGeometry, RTCBVH).
template <class Handle, void (*Release)(Handle)>
class handle {
 public:
  handle() = default;
  explicit handle(Handle h) : h_(h) {}
  handle(const handle&) = delete;
  handle& operator=(const handle&) = delete;
  handle(handle&& o) noexcept : h_(o.h_) { o.h_ = nullptr; }
  handle& operator=(handle&& o) noexcept {
    std::swap(h_, o.h_);
    return *this;
  }
  ~handle() {
    if (h_) Release(h_);
  }
  /// The Embree handle.
  Handle get() const { return h_; }

 private:
  Handle h_ = nullptr;
};

/// An owned RTCScene.
using scene_handle = handle<RTCScene, &rtcReleaseScene>;
/// An owned RTCGeometry.
using geometry_handle = handle<RTCGeometry, &rtcReleaseGeometry>;
/// An owned RTCBVH.
using bvh_handle = handle<RTCBVH, &rtcReleaseBVH>;

/// Embree's build quality named by a setting value ("low", "medium", "high").
inline RTCBuildQuality build_quality(const std::string& q) {
  if (q == "low") return RTC_BUILD_QUALITY_LOW;
  if (q == "medium") return RTC_BUILD_QUALITY_MEDIUM;
  return RTC_BUILD_QUALITY_HIGH;
}

/// A new geometry of `type` on device `d`; the error names `what` ("triangle", "user").
inline RTCGeometry new_geometry(const device& d, RTCGeometryType type, const std::string& what) {
  RTCGeometry g = rtcNewGeometry(d.get(), type);
  d.check("rtcNewGeometry(" + what + ")");
  return g;
}

/// A new buffer of `count` elements of `stride` bytes for geometry `g`; where Embree gives none,
/// `g` is released and the error names `what` ("triangle", "sphere point").
inline void* new_buffer(const device& d, RTCGeometry g, RTCBufferType type, RTCFormat format,
                        std::size_t stride, std::size_t count, const std::string& what) {
  void* b = rtcSetNewGeometryBuffer(g, type, 0, format, stride, count);
  if (!b) {
    rtcReleaseGeometry(g);
    d.check("rtcSetNewGeometryBuffer(" + what + ")");
    RAYPROBE_THROW(
        rayprobe::error("rayprobe.embree", "rtcSetNewGeometryBuffer(" + what + ") gave no buffer"));
  }
  return b;
}

/// A new scene on device `d` built at quality `q`, with Embree's robust traversal or without.
inline scene_handle new_scene(const device& d, RTCBuildQuality q, bool robust) {
  scene_handle s(rtcNewScene(d.get()));
  d.check("rtcNewScene");
  rtcSetSceneFlags(s.get(), robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE);
  rtcSetSceneBuildQuality(s.get(), q);
  d.check("rtcSetSceneFlags/rtcSetSceneBuildQuality");
  return s;
}

}  // namespace rayprobe::embree
