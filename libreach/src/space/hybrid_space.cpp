// SPDX-License-Identifier: Apache-2.0
#include "reach/space/hybrid_space.h"

#include <algorithm>
#include <set>
#include <utility>

#include "reach/core/error.h"

namespace reach {

HybridSpace::HybridSpace(std::vector<Mode> modes) : modes_(std::move(modes)) {
  REACH_THROW_UNLESS(!modes_.empty(), ModelError, "hybrid space: at least one mode is required");
  std::set<std::string> names;
  offsets_.push_back(0);
  for (const Mode& m : modes_) {
    REACH_THROW_UNLESS(names.insert(m.name).second, ModelError,
                       "hybrid space: mode name '" << m.name << "' is used twice");
    REACH_THROW_UNLESS(offsets_.back() <= kMaxStates - m.grid.size(), ModelError,
                       "hybrid space: more than " << kMaxStates << " states");
    offsets_.push_back(offsets_.back() + m.grid.size());
  }
}

std::optional<Index> HybridSpace::mode_index(const std::string& name) const {
  for (std::size_t q = 0; q < modes_.size(); ++q)
    if (modes_[q].name == name) return static_cast<Index>(q);
  return std::nullopt;
}

HybridSpace::Location HybridSpace::locate(Index flat_index) const {
  REACH_THROW_UNLESS(flat_index >= 0 && flat_index < size(), ModelError,
                     "hybrid space: state " << flat_index << " out of range [0, " << size() << ")");
  auto it = std::upper_bound(offsets_.begin(), offsets_.end(), flat_index);
  auto q = static_cast<Index>(it - offsets_.begin()) - 1;
  return {q, flat_index - offsets_[static_cast<std::size_t>(q)]};
}

}  // namespace reach
