#pragma once
/// \file tp/camera.hpp
/// The SPD camera: rays from the eye through the pixel *corners* of a width × height image,
/// (width + 1) × (height + 1) of them (SPD Readme, testing procedure 6).
///
/// NFF's `angle` is measured between the centres of the outermost pixel columns (and rows), so
/// the outermost corners lie half a pixel beyond: at ±tan(angle/2)·width/(width − 1) in tangent
/// space horizontally, likewise vertically with the height. Row 0 is the top of the image.

#include <cmath>
#include <string>

#include <glm/geometric.hpp>

#include "../probe/error.hpp"
#include "../scene/ray.hpp"
#include "../scene/scene.hpp"

namespace rayprobe::tp {

using scene::vec3;

/// Primary rays through the pixel corners of a view.
class corner_camera {
 public:
  /// The camera of view v at width × height pixels; usage_error for a degenerate view.
  corner_camera(const scene::view& v, int width, int height);

  /// Pixels across.
  int width() const { return width_; }
  /// Pixels down.
  int height() const { return height_; }
  /// Corner rays across (width + 1).
  int columns() const { return width_ + 1; }
  /// Corner rays down (height + 1).
  int rows() const { return height_ + 1; }
  /// Tangent-space coordinate of the outermost corner columns (±), tan(angle/2)·w/(w − 1).
  double extent_x() const { return ex_; }
  /// Tangent-space coordinate of the outermost corner rows (±).
  double extent_y() const { return ey_; }
  /// Unit direction of the corner ray at column c (0 = left) and row r (0 = top).
  vec3 direction(int c, int r) const {
    const double x = (2.0 * c / width_ - 1.0) * ex_;
    const double y = (1.0 - 2.0 * r / height_) * ey_;
    return glm::normalize(forward_ + x * right_ + y * up_);
  }
  /// The corner ray at column c and row r, from the eye over [0, inf].
  scene::ray ray(int c, int r) const {
    scene::ray q;
    q.origin = from_;
    q.dir = direction(c, r);
    q.tmin = 0;
    q.tmax = scene::infinity;
    return q;
  }
  /// The eye point.
  const vec3& eye() const { return from_; }
  /// Unit view direction, right and up vectors of the image plane.
  const vec3& forward() const { return forward_; }
  const vec3& right() const { return right_; }
  const vec3& up() const { return up_; }

 private:
  int width_, height_;
  double ex_ = 0, ey_ = 0;
  vec3 from_, forward_, right_, up_;
};

inline corner_camera::corner_camera(const scene::view& v, int width, int height)
    : width_(width), height_(height), from_(v.from) {
  auto fail = [](const std::string& what) {
    RAYPROBE_THROW(rayprobe::usage_error("rayprobe.tp", "camera: " + what));
  };
  if (width < 2 || height < 2 || width > (1 << 16) || height > (1 << 16))
    fail("resolution " + std::to_string(width) + "x" + std::to_string(height) +
         " is outside 2..65536");
  if (!(v.angle > 0.0 && v.angle < 180.0))
    fail("view angle " + std::to_string(v.angle) + " is not in (0, 180) degrees");
  const vec3 w = v.at - v.from;
  const double lw = glm::length(w);
  if (!(lw > 0.0) || !std::isfinite(lw)) fail("'from' and 'at' coincide or are not finite");
  forward_ = w / lw;
  const vec3 r = glm::cross(forward_, v.up);
  const double lr = glm::length(r);
  if (!(lr > 1e-12 * glm::length(v.up)) || !std::isfinite(lr))
    fail("'up' is zero or parallel to the view direction");
  right_ = r / lr;
  up_ = glm::cross(right_, forward_);
  const double half = std::tan(v.angle * 0.5 * 3.14159265358979323846 / 180.0);
  ex_ = half * width / (width - 1.0);
  ey_ = half * height / (height - 1.0);
}

}  // namespace rayprobe::tp
