// SPDX-License-Identifier: Apache-2.0
#include "axis_list_table.h"

#include <cmath>

namespace reach::detail {

std::optional<AxisListTable> AxisListTable::build(const GridModel& model, Index mode,
                                                  double max_lists) {
  const ModeModel& mm = model.modes[static_cast<std::size_t>(mode)];
  if (!noise_is_separable(mm.noise)) return std::nullopt;
  const Grid& grid = model.grid;
  const Index d = grid.dimension();
  const auto actions = static_cast<std::size_t>(model.actions.size());
  AxisListTable t;
  t.axes_.resize(static_cast<std::size_t>(d));
  double lists = 0;
  for (Index j = 0; j < d; ++j) {
    Axis& ax = t.axes_[static_cast<std::size_t>(j)];
    for (Index k = 0; k < d; ++k)
      if (mm.dynamics->depends_on(j, k)) ax.deps.push_back(k);
    ax.dep_stride.assign(ax.deps.size(), 0);
    for (std::size_t k = ax.deps.size(); k-- > 0;) {
      ax.dep_stride[k] = static_cast<Index>(ax.combinations);
      ax.combinations *= static_cast<std::size_t>(grid.axis(ax.deps[k]).size());
    }
    lists += static_cast<double>(ax.combinations) * static_cast<double>(actions);
    if (lists > max_lists) return std::nullopt;
  }
  // Expressions are not thread-safe: this thread's own copy of the dynamics.
  const std::unique_ptr<Dynamics> f = mm.dynamics->clone();
  std::vector<Real> x(static_cast<std::size_t>(d)), mean(x.size());
  std::vector<Entry> scratch;
  t.start_.push_back(0);
  for (Index j = 0; j < d; ++j) {
    Axis& ax = t.axes_[static_cast<std::size_t>(j)];
    ax.first_list = t.start_.size() - 1;
    for (std::size_t a = 0; a < actions; ++a) {
      const Eigen::VectorXd u = model.actions.input(static_cast<ActionId>(a));
      for (std::size_t c = 0; c < ax.combinations; ++c) {
        for (Index k = 0; k < d; ++k)
          x[static_cast<std::size_t>(k)] = grid.axis(k).center(0);
        auto rest = static_cast<Index>(c);
        for (std::size_t k = ax.deps.size(); k-- > 0;) {
          const reach::Axis& dep = grid.axis(ax.deps[k]);
          x[static_cast<std::size_t>(ax.deps[k])] = dep.center(rest % dep.size());
          rest /= dep.size();
        }
        f->apply(x.data(), u.data(), mean.data());
        const Real m = mean[static_cast<std::size_t>(j)];
        if (!std::isfinite(m)) return std::nullopt;
        axis_distribution(grid.axis(j), model.boundaries[static_cast<std::size_t>(j)], mm.noise, j,
                          m, scratch);
        t.entries_.insert(t.entries_.end(), scratch.begin(), scratch.end());
        t.start_.push_back(t.entries_.size());
      }
    }
  }
  return t;
}

}  // namespace reach::detail
