// SPDX-License-Identifier: Apache-2.0
#include "reach/bounds/covering_bounds.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "reach/core/error.h"

namespace reach {

namespace {

std::pair<CoveringFunction, CoveringFunction> bounds_at_step(const StateSet& set,
                                                             const GridModel& model, Index k) {
  const bool open = noise_has_density(model);
  constexpr Real inf = std::numeric_limits<Real>::infinity();
  const Grid& grid = model.grid;
  const auto d = static_cast<std::size_t>(grid.dimension());
  const auto n = static_cast<std::size_t>(model.num_states());
  std::vector<Real> lo(d), hi(d), vmin(n), vmax(n);
  for (Index c = 0; c < grid.size(); ++c) {
    Index rest = c;
    for (std::size_t j = d; j-- > 0;) {
      const Axis& ax = grid.axis(static_cast<Index>(j));
      const Index i = rest % ax.size();
      rest /= ax.size();
      lo[j] = ax.domain_lo() + static_cast<Real>(i) * ax.step();
      hi[j] = ax.domain_lo() + static_cast<Real>(i + 1) * ax.step();
      if (!open) {  // the closed cell inside the open box
        lo[j] = std::nextafter(lo[j], -inf);
        hi[j] = std::nextafter(hi[j], inf);
      }
    }
    for (Index q = 0; q < model.num_modes(); ++q) {
      const auto r = set.covering_range(lo.data(), hi.data(), q, k);
      REACH_THROW_UNLESS(r.has_value(), UnsupportedError,
                         "this set cannot bound its covering function over a cell (a sampled "
                         "covering function, or a plugin's set without covering_range); a bounds "
                         "solve needs it");
      const auto s = static_cast<std::size_t>(model.state_index(q, c));
      vmin[s] = r->first;
      vmax[s] = r->second;
    }
  }
  return {CoveringFunction::compact(std::move(vmin)), CoveringFunction::compact(std::move(vmax))};
}

}  // namespace

bool noise_has_density(const GridModel& model) {
  for (const ModeModel& m : model.modes) {
    if (const auto* g = std::get_if<GaussianNoise>(&m.noise)) {
      if ((g->sigma.array() <= 0).any()) return false;
    } else if (const auto* u = std::get_if<UniformNoise>(&m.noise)) {
      if ((u->hi.array() <= u->lo.array()).any()) return false;
    } else {
      return false;
    }
  }
  return true;
}

CoveringBounds covering_bounds_on_grid(const StateSet& set, const GridModel& model, Index horizon) {
  if (!set.depends_on_step()) {
    auto [a, b] = bounds_at_step(set, model, 0);
    return {CoveringSequence::constant(std::move(a)), CoveringSequence::constant(std::move(b))};
  }
  std::vector<CoveringFunction> mins, maxs;
  for (Index k = 0; k <= horizon; ++k) {
    auto [a, b] = bounds_at_step(set, model, k);
    mins.push_back(std::move(a));
    maxs.push_back(std::move(b));
  }
  return {CoveringSequence::time_indexed(std::move(mins)),
          CoveringSequence::time_indexed(std::move(maxs))};
}

}  // namespace reach
