// SPDX-License-Identifier: Apache-2.0
// PTZ footprint geometry against hand calculations.
#include <catch2/catch.hpp>

#include <cmath>

#include "reach/surveillance/camera_geometry.h"
#include "reach/surveillance/visibility.h"

using namespace reach::surveillance;

namespace {
constexpr double kDeg = M_PI / 180;

bool has_vertex(const Footprint& f, const Eigen::Vector2d& v, double tol = 1e-9) {
  for (const auto& p : f.vertices)
    if ((p - v).norm() < tol) return true;
  return false;
}
}  // namespace

TEST_CASE("Looking straight down gives a rectangle below the optical center",
          "[surveillance][geometry]") {
  CameraGeometry c;  // the paper's calibration
  const Eigen::Vector3d o = optical_center(c, 0, M_PI / 2);
  // Ry(pi/2) maps the offset (x, y, z) to (z, y, -x): o = base + (D + z_off, y_off, -x_off).
  CHECK(o.x() == Approx(c.position.x() + c.pan_arm + c.offset.z()));
  CHECK(o.y() == Approx(c.position.y() + c.offset.y()));
  CHECK(o.z() == Approx(c.height - c.offset.x()));
  const Footprint f = footprint(c, 0, M_PI / 2);
  CHECK_FALSE(f.clipped);
  // Ray (lambda, x_im, -y_im) becomes (-y_im, x_im, -lambda): half sizes h/2 o_z/lambda along x
  // and w/2 o_z/lambda along y (hand calculation).
  const double hx = 0.5 * c.sensor_height * o.z() / c.focal_length;
  const double hy = 0.5 * c.sensor_width * o.z() / c.focal_length;
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0})
      CHECK(has_vertex(f, Eigen::Vector2d(o.x() + sx * hx, o.y() + sy * hy)));
  CHECK((f.axis_point - o.head<2>()).norm() < 1e-12);
  // Zoom 2 halves the footprint.
  const Footprint z = footprint(c, 0, M_PI / 2, 2.0);
  CHECK(has_vertex(z, Eigen::Vector2d(o.x() + hx / 2, o.y() + hy / 2)));
}

TEST_CASE("Pan and tilt conventions", "[surveillance][geometry]") {
  CameraGeometry c;
  c.pan_arm = 0;
  c.offset.setZero();
  c.position = {1.0, 2.0};
  // Tilt 45 deg down along +x (pan 0): the axis meets the ground H ahead.
  CHECK(footprint(c, 0, 45 * kDeg).axis_point.isApprox(Eigen::Vector2d(1.0 + c.height, 2.0)));
  // Pan -90 deg looks along -y.
  CHECK(footprint(c, -90 * kDeg, 45 * kDeg)
            .axis_point.isApprox(Eigen::Vector2d(1.0, 2.0 - c.height)));
  // Tilt 60 deg: distance H / tan(60 deg).
  const double d = c.height / std::tan(60 * kDeg);
  CHECK(footprint(c, 30 * kDeg, 60 * kDeg)
            .axis_point.isApprox(
                Eigen::Vector2d(1.0 + d * std::cos(30 * kDeg), 2.0 + d * std::sin(30 * kDeg))));
}

TEST_CASE("Table I: from pan -52 deg, tilt 40 deg the camera sees the evader start",
          "[surveillance][geometry][paper]") {
  CameraGeometry c;  // camera at (0, 4.55), H = 2.5, ...
  const Footprint f = footprint(c, -52 * kDeg, 40 * kDeg);
  CHECK(disc_meets_footprint(f, Eigen::Vector2d(1.9, 2.0), 0.06));
  CHECK(distance_to_footprint(f, Eigen::Vector2d(1.9, 2.0)) == 0.0);  // inside, not just touching
  // A camera turned 20 degrees away does not.
  CHECK_FALSE(
      disc_meets_footprint(footprint(c, -32 * kDeg, 40 * kDeg), Eigen::Vector2d(1.9, 2.0), 0.06));
  // With either sign convention flipped, Table I's start would not be seen: R_z(-theta) at
  // theta = -52 deg is the pan +52 deg, and R_y(-psi) at psi = 40 deg is the tilt -40 deg.
  CHECK_FALSE(
      disc_meets_footprint(footprint(c, 52 * kDeg, 40 * kDeg), Eigen::Vector2d(1.9, 2.0), 0.06));
  CHECK_FALSE(
      disc_meets_footprint(footprint(c, -52 * kDeg, -40 * kDeg), Eigen::Vector2d(1.9, 2.0), 0.06));
}

TEST_CASE("Rays that miss the ground are clipped at max_range", "[surveillance][geometry]") {
  CameraGeometry c;
  c.max_range = 8;
  // Tilt 1 deg: the upper image corners point above the horizon (half FOV 2.6 deg).
  const Footprint f = footprint(c, 0, 1 * kDeg);
  CHECK(f.clipped);
  const Eigen::Vector2d o = optical_center(c, 0, 1 * kDeg).head<2>();
  double farthest = 0;
  for (const auto& v : f.vertices)
    farthest = std::max(farthest, (v - o).norm());
  CHECK(farthest == Approx(8.0));
  for (const auto& v : f.vertices)
    CHECK(v.allFinite());
  CHECK_FALSE(footprint(c, 0, 40 * kDeg).clipped);
}

TEST_CASE("Footprints are convex and counter-clockwise", "[surveillance][geometry]") {
  CameraGeometry c;
  for (double pan = -90; pan <= 0; pan += 15)
    for (double tilt = 33; tilt <= 90; tilt += 7) {
      const Footprint f = footprint(c, pan * kDeg, tilt * kDeg);
      for (std::size_t i = 0; i < 4; ++i) {
        const Eigen::Vector2d a = f.vertices[i], b = f.vertices[(i + 1) % 4],
                              d = f.vertices[(i + 2) % 4];
        const Eigen::Vector2d e1 = b - a, e2 = d - b;
        INFO("pan " << pan << " tilt " << tilt);
        CHECK(e1.x() * e2.y() - e1.y() * e2.x() > 0);
      }
      // The axis point lies inside.
      CHECK(distance_to_footprint(f, f.axis_point) == 0.0);
    }
}
