// SPDX-License-Identifier: Apache-2.0
#include "reach/surveillance/camera_geometry.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "reach/core/error.h"

namespace reach::surveillance {

namespace {

Eigen::Matrix3d rotation(double pan, double tilt) {
  return (Eigen::AngleAxisd(pan, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()))
      .toRotationMatrix();
}

// Where the ray o + t d meets z = 0, or its clipped stand-in.
Eigen::Vector2d ground_point(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range,
                             bool& clipped) {
  const Eigen::Vector2d horizontal = d.head<2>();
  if (d.z() < 0) {
    const double t = -o.z() / d.z();
    const Eigen::Vector2d hit = o.head<2>() + t * horizontal;
    if ((hit - o.head<2>()).norm() <= max_range) return hit;
  }
  clipped = true;
  const double n = horizontal.norm();
  if (n == 0) return o.head<2>();
  return o.head<2>() + max_range * horizontal / n;
}

}  // namespace

void CameraGeometry::validate() const {
  REACH_THROW_UNLESS(std::isfinite(height) && height > 0, ModelError,
                     "camera: height H must be > 0, got " << height);
  REACH_THROW_UNLESS(std::isfinite(focal_length) && focal_length > 0, ModelError,
                     "camera: focal length must be > 0, got " << focal_length);
  REACH_THROW_UNLESS(
      sensor_width > 0 && sensor_height > 0, ModelError,
      "camera: sensor size must be > 0, got " << sensor_width << " x " << sensor_height);
  REACH_THROW_UNLESS(max_range > 0, ModelError, "camera: max_range must be > 0");
  REACH_THROW_UNLESS(offset.allFinite() && position.allFinite() && std::isfinite(pan_arm),
                     ModelError, "camera: offsets and position must be finite");
}

Eigen::Vector3d optical_center(const CameraGeometry& c, double pan, double tilt) {
  const Eigen::Vector3d base(c.position.x(), c.position.y(), c.height);
  return base + Eigen::AngleAxisd(pan, Eigen::Vector3d::UnitZ()) *
                    (Eigen::Vector3d(c.pan_arm, 0, 0) +
                     Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()) * c.offset);
}

Eigen::Vector3d ray_direction(double pan, double tilt, double lambda, double x_im, double y_im) {
  // Inverting the projection: p_oc proportional to (lambda, x_im, -y_im).
  return rotation(pan, tilt) * Eigen::Vector3d(lambda, x_im, -y_im);
}

Footprint footprint(const CameraGeometry& c, double pan, double tilt, double zoom) {
  const Eigen::Vector3d o = optical_center(c, pan, tilt);
  const double lambda = c.focal_length * zoom;
  const double w = 0.5 * c.sensor_width, h = 0.5 * c.sensor_height;
  Footprint f;
  const double corners[4][2] = {{w, h}, {-w, h}, {-w, -h}, {w, -h}};
  // The rotation once for the five rays (ray_direction's, the same matrix to the last bit).
  const Eigen::Matrix3d R = rotation(pan, tilt);
  for (int i = 0; i < 4; ++i)
    f.vertices[static_cast<std::size_t>(i)] = ground_point(
        o, R * Eigen::Vector3d(lambda, corners[i][0], -corners[i][1]), c.max_range, f.clipped);
  bool axis_clipped = false;
  f.axis_point = ground_point(o, R * Eigen::Vector3d(lambda, 0, -0.0), c.max_range, axis_clipped);
  // Orient counter-clockwise (the image-to-ground map may mirror).
  double area2 = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& a = f.vertices[i];
    const auto& b = f.vertices[(i + 1) % 4];
    area2 += a.x() * b.y() - a.y() * b.x();
  }
  if (area2 < 0) std::reverse(f.vertices.begin(), f.vertices.end());
  return f;
}

double distance_to_footprint(const Footprint& f, const Eigen::Vector2d& p) {
  bool inside = true;
  double best = INFINITY;
  for (std::size_t i = 0; i < 4; ++i) {
    const Eigen::Vector2d& a = f.vertices[i];
    const Eigen::Vector2d& b = f.vertices[(i + 1) % 4];
    const Eigen::Vector2d e = b - a, q = p - a;
    const double cross = e.x() * q.y() - e.y() * q.x();
    if (cross < 0) inside = false;
    const double len2 = e.squaredNorm();
    const double t = len2 > 0 ? std::clamp(q.dot(e) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (q - t * e).norm());
  }
  return inside ? 0.0 : best;
}

}  // namespace reach::surveillance
