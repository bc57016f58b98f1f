// SPDX-License-Identifier: Apache-2.0
#include "reach/space/grid.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "reach/core/error.h"

namespace reach {

namespace {
std::vector<Index> axis_sizes(const std::vector<Axis>& axes) {
  REACH_THROW_UNLESS(!axes.empty(), ModelError, "grid: at least one axis is required");
  std::vector<Index> sizes;
  std::set<std::string> names;
  for (const Axis& a : axes) {
    REACH_THROW_UNLESS(names.insert(a.name()).second, ModelError,
                       "grid: axis name '" << a.name() << "' is used twice");
    sizes.push_back(a.size());
  }
  return sizes;
}
}  // namespace

Grid::Grid(std::vector<Axis> axes) : axes_(std::move(axes)), layout_(axis_sizes(axes_)) {}

std::optional<Index> Grid::axis_index(const std::string& name) const {
  for (std::size_t j = 0; j < axes_.size(); ++j)
    if (axes_[j].name() == name) return static_cast<Index>(j);
  return std::nullopt;
}

void Grid::center(Index flat_index, std::span<Real> point) const {
  for (std::size_t j = 0; j < axes_.size(); ++j) {
    Index s = layout_.stride(static_cast<Index>(j));
    Index i = flat_index / s;
    flat_index -= i * s;
    point[j] = axes_[j].center(i);
  }
}

std::vector<Real> Grid::center(Index flat_index) const {
  std::vector<Real> point(axes_.size());
  center(flat_index, point);
  return point;
}

std::optional<Index> Grid::cell_of(std::span<const Real> point) const {
  Index index = 0;
  for (std::size_t j = 0; j < axes_.size(); ++j) {
    Index i = axes_[j].cell_of(point[j]);
    if (i < 0) return std::nullopt;
    index += i * layout_.stride(static_cast<Index>(j));
  }
  return index;
}

Real Grid::interpolate(std::span<const Real> values, std::span<const Real> point) const {
  const std::size_t d = axes_.size();
  std::vector<Index> base(d);
  std::vector<Real> frac(d);
  for (std::size_t j = 0; j < d; ++j) {
    const Axis& a = axes_[j];
    if (a.size() == 1) {
      base[j] = 0;
      frac[j] = 0;
      continue;
    }
    Real t = (point[j] - a.center(0)) / a.step();
    t = std::clamp<Real>(t, 0.0, static_cast<Real>(a.size() - 1));
    base[j] = std::min<Index>(static_cast<Index>(std::floor(t)), a.size() - 2);
    frac[j] = t - static_cast<Real>(base[j]);
  }
  Real sum = 0;
  for (std::size_t corner = 0; corner < (std::size_t{1} << d); ++corner) {
    Real w = 1;
    Index index = 0;
    for (std::size_t j = 0; j < d; ++j) {
      const bool up = (corner >> j) & 1;
      if (up && axes_[j].size() == 1) {
        w = 0;
        break;
      }
      w *= up ? frac[j] : 1 - frac[j];
      index += (base[j] + (up ? 1 : 0)) * layout_.stride(static_cast<Index>(j));
    }
    if (w != 0) sum += w * values[static_cast<std::size_t>(index)];
  }
  return sum;
}

}  // namespace reach
