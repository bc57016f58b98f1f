// SPDX-License-Identifier: Apache-2.0
// Visibility covering functions (paper Sec. III): the probability that evader i's disc meets the
// camera's field of view,
//   p_{i,k}(x) = P(FOV(x) meets O_k^(i)) = sum over ground cells c of P(center_k in c) 1[dist(c,
//   FOV(x)) <= r],
// with the evader's center represented by its ground-grid cell center. For independent evaders,
// all visible (S2) has covering prod_i p_i, some not visible (S4) 1 - prod_i p_i.
#pragma once

#include <vector>
#include "reach/surveillance/camera_geometry.h"

#include "reach/surveillance/evader.h"

namespace reach::surveillance {

/// True if the disc of `radius` around `center` meets the footprint.
inline bool disc_meets_footprint(const Footprint& f, const Eigen::Vector2d& center, double radius) {
  return distance_to_footprint(f, center) <= radius;
}

/// p(x) for one evader at one step.
double visibility_probability(const Marginal& marginal, const Footprint& f, double radius);

/// The covering function of S1 on the ground (paper Sec. III): the probability that ground
/// point x_G lies in the union of the evaders' discs at one step,
///   p_S1(x_G) = 1 - prod_i (1 - P(|x_G - center_i| <= r)),
/// evaluated at the centers of `grid`'s cells (row-major, y outer; see GroundGrid::cell_of).
std::vector<double> ground_coverage(const std::vector<const Marginal*>& evaders,
                                    const GroundGrid& grid, double radius);

}  // namespace reach::surveillance
