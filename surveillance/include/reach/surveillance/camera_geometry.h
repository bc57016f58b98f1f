// SPDX-License-Identifier: Apache-2.0
// PTZ camera geometry (paper Sec. IV, Fig. 1): where the camera looks on the ground plane.
//
// A point p_oc in the optical-center frame (x_oc along the optical axis, y_oc and z_oc spanning
// the image) has world coordinates (paper, unnumbered equation before (9)):
//   p_w = [x_c, y_c, H] + R_theta ([D, 0, 0] + R_psi ([x_off, y_off, z_off] + p_oc))
// with (x_c, y_c) the camera's position in the arena. The paper does not state the rotation
// conventions; Table I fixes them (docs/surveillance.md): pan theta rotates about the world z
// axis, theta = 0 looking along +x and theta = -90 deg along -y; tilt psi rotates about the
// pan-rotated y axis, positive psi looking down. So R_theta = Rz(theta), R_psi = Ry(psi).
//
// Pinhole projection: x_im = lambda y_oc / x_oc, y_im = -lambda z_oc / x_oc, lambda = lambda_1
// zeta. The field of view's footprint is the quadrilateral where the rays through the four image
// corners (x_im, y_im) = (+-w/2, +-h/2) meet z = 0. A corner ray that misses the ground, or meets
// it farther than max_range (horizontal distance from the optical center), is clipped at
// max_range along its horizontal direction, and the footprint is marked clipped.
// Units: meters and radians.
#pragma once

#include <array>

#include <Eigen/Core>

namespace reach::surveillance {

struct CameraGeometry {
  double height = 2.5;                            ///< H
  double pan_arm = 0.124;                         ///< D
  Eigen::Vector3d offset{0.1485, -0.0275, 0.02};  ///< x_off, y_off, z_off
  double focal_length = 0.0297;                   ///< lambda_1 (zoom 1)
  double sensor_width = 0.0036;                   ///< image width w (1/4-inch sensor)
  double sensor_height = 0.0027;                  ///< image height h
  Eigen::Vector2d position{0.0, 4.55};            ///< camera base in the arena
  double max_range = 20.0;                        ///< clipping distance for corner rays

  /// Throws ModelError on non-positive sizes or non-finite values.
  void validate() const;
};

/// The ground footprint of the field of view: a convex quadrilateral, counter-clockwise.
struct Footprint {
  std::array<Eigen::Vector2d, 4> vertices;
  Eigen::Vector2d axis_point;  ///< where the optical axis meets the ground (clipped likewise)
  bool clipped = false;
};

/// World position of the optical center for pan theta and tilt psi.
Eigen::Vector3d optical_center(const CameraGeometry& camera, double pan, double tilt);
/// World direction of the ray through image point (x_im, y_im) at focal length lambda.
Eigen::Vector3d ray_direction(double pan, double tilt, double lambda, double x_im, double y_im);
Footprint footprint(const CameraGeometry& camera, double pan, double tilt, double zoom = 1.0);

/// Distance from p to the (convex, counter-clockwise) footprint; 0 inside.
double distance_to_footprint(const Footprint& f, const Eigen::Vector2d& p);

}  // namespace reach::surveillance
