// SPDX-License-Identifier: Apache-2.0
// A hybrid state space: finitely many named discrete modes q, each with its own continuous grid.
//
// Flattening: modes in order, each mode's grid contiguous:
//   index(q, i) = offset(q) + i,   offset(0) = 0, offset(q+1) = offset(q) + grid(q).size().
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "reach/core/types.h"
#include "reach/space/grid.h"

namespace reach {

struct Mode {
  std::string name;
  Grid grid;
};

class HybridSpace {
 public:
  /// Throws ModelError on zero modes, duplicate names or more than kMaxStates states in total.
  explicit HybridSpace(std::vector<Mode> modes);

  Index num_modes() const { return static_cast<Index>(modes_.size()); }
  Index size() const { return offsets_.back(); }
  const Mode& mode(Index q) const { return modes_[static_cast<std::size_t>(q)]; }
  std::optional<Index> mode_index(const std::string& name) const;
  Index offset(Index q) const { return offsets_[static_cast<std::size_t>(q)]; }
  Index flat(Index q, Index grid_index) const { return offset(q) + grid_index; }

  struct Location {
    Index mode;
    Index grid_index;
  };
  /// Mode and grid index of flat index i (binary search over offsets).
  Location locate(Index flat_index) const;

 private:
  std::vector<Mode> modes_;
  std::vector<Index> offsets_;
};

}  // namespace reach
