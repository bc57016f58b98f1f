// SPDX-License-Identifier: Apache-2.0
#include "reach/model/grid_covering.h"

#include <cstdint>

namespace reach {

CoveringFunction covering_at_step(const StateSet& set, const GridModel& model, Index k) {
  const Index n = model.num_states();
  const Index cells = model.grid.size();
  std::vector<Real> values(static_cast<std::size_t>(n));
  std::vector<Real> x(static_cast<std::size_t>(model.grid.dimension()));
  for (Index q = 0; q < model.num_modes(); ++q)
    for (Index c = 0; c < cells; ++c) {
      model.grid.center(c, x);
      const Real p = set.covering(x.data(), q, k);
      values[static_cast<std::size_t>(model.state_index(q, c))] = p;
    }
  return CoveringFunction::compact(std::move(values));
}

CoveringSequence covering_on_grid(const StateSet& set, const GridModel& model, Index horizon) {
  if (!set.depends_on_step()) return CoveringSequence::constant(covering_at_step(set, model, 0));
  std::vector<CoveringFunction> steps;
  for (Index k = 0; k <= horizon; ++k)
    steps.push_back(covering_at_step(set, model, k));
  return CoveringSequence::time_indexed(std::move(steps));
}

}  // namespace reach
