// SPDX-License-Identifier: Apache-2.0
#include "reach/surveillance/visibility.h"

#include <algorithm>
#include <cmath>

namespace reach::surveillance {

double visibility_probability(const Marginal& m, const Footprint& f, double radius) {
  if (m.cells.empty()) return 0;
  // Cull by bounding boxes: most camera states look far from the evader.
  Eigen::Vector2d lo = f.vertices[0], hi = f.vertices[0];
  for (const auto& v : f.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  lo.array() -= radius;
  hi.array() += radius;
  if (lo.x() > m.hi.x() || lo.y() > m.hi.y() || hi.x() < m.lo.x() || hi.y() < m.lo.y()) return 0;
  double p = 0;
  for (std::size_t i = 0; i < m.cells.size(); ++i) {
    const Eigen::Vector2d& c = m.center[i];
    if (c.x() < lo.x() || c.x() > hi.x() || c.y() < lo.y() || c.y() > hi.y()) continue;
    if (disc_meets_footprint(f, c, radius)) p += m.probability[i];
  }
  return std::min(p, 1.0);
}

std::vector<double> ground_coverage(const std::vector<const Marginal*>& evaders,
                                    const GroundGrid& grid, double radius) {
  const Index nx = grid.nx(), ny = grid.ny();
  std::vector<double> miss(static_cast<std::size_t>(nx * ny), 1.0);
  std::vector<double> covered(miss.size());
  const auto reach_cells = static_cast<Index>(std::ceil(radius / grid.cell)) + 1;
  for (const Marginal* m : evaders) {
    std::fill(covered.begin(), covered.end(), 0.0);
    // Spread each cell's mass over the ground cells whose centers lie within the radius.
    for (std::size_t i = 0; i < m->cells.size(); ++i) {
      const Index ci = m->cells[i] % nx, cj = m->cells[i] / nx;
      for (Index j = std::max<Index>(0, cj - reach_cells); j <= std::min(ny - 1, cj + reach_cells);
           ++j)
        for (Index k = std::max<Index>(0, ci - reach_cells);
             k <= std::min(nx - 1, ci + reach_cells); ++k) {
          const Eigen::Vector2d g = grid.center(j * nx + k);
          if ((g - m->center[i]).norm() <= radius)
            covered[static_cast<std::size_t>(j * nx + k)] += m->probability[i];
        }
    }
    for (std::size_t c = 0; c < miss.size(); ++c)
      miss[c] *= 1 - std::min(covered[c], 1.0);
  }
  for (auto& v : miss)
    v = 1 - v;
  return miss;
}

}  // namespace reach::surveillance
