// SPDX-License-Identifier: Apache-2.0
#include "reach/model/grid_covering.h"

#include <cstdint>

namespace reach {

CoveringFunction covering_at_step(const StateSet& set, const GridModel& model, Index k) {
  const Index n = model.num_states();
  const Index cells = model.grid.size();
  std::vector<Real> values(static_cast<std::size_t>(n));
  std::vector<Real> x(static_cast<std::size_t>(model.grid.dimension()));
  bool binary = true;
  for (Index q = 0; q < model.num_modes(); ++q)
    for (Index c = 0; c < cells; ++c) {
      model.grid.center(c, x);
      const Real p = set.covering(x.data(), q, k);
      values[static_cast<std::size_t>(model.state_index(q, c))] = p;
      binary = binary && (p == 0 || p == 1);
    }
  bool constant = true;
  for (Real v : values)
    constant = constant && v == values.front();
  if (constant) return CoveringFunction::constant(n, values.front());
  if (binary) {
    std::vector<std::uint8_t> member(values.size());
    for (std::size_t i = 0; i < values.size(); ++i)
      member[i] = values[i] == 1;
    return CoveringFunction::indicator(std::move(member));
  }
  return CoveringFunction::dense(std::move(values));
}

CoveringSequence covering_on_grid(const StateSet& set, const GridModel& model, Index horizon) {
  if (!set.depends_on_step()) return CoveringSequence::constant(covering_at_step(set, model, 0));
  std::vector<CoveringFunction> steps;
  for (Index k = 0; k <= horizon; ++k)
    steps.push_back(covering_at_step(set, model, k));
  return CoveringSequence::time_indexed(std::move(steps));
}

}  // namespace reach
