// SPDX-License-Identifier: Apache-2.0
// Internal to the factored kernel (factored_kernel.cpp, factored_operator.cpp): the per-axis
// factor tables of each mode and the workspace of one expectation.
#pragma once

#include <vector>

#include "reach/model/contraction_layout.h"
#include "reach/model/factored_kernel.h"

namespace reach {

// The factor tables of one mode: per step i and action a, for every combination of the
// coordinates f_i depends on, the probabilities of axis i's cells as a band [lo, lo + len).
struct FactoredKernel::ModeTables {
  struct Table {
    std::vector<Index> lo, len;
    std::vector<std::size_t> start;
    std::vector<Real> p;
    std::vector<Real> sum;  // per row: the sum of its factors
  };
  struct Level {
    ContractionStep shape;
    std::vector<Table> per_action;
  };
  Index mode = 0;
  std::vector<Level> levels;
  bool indexed_by_cell = true;             // the last step's src is every axis
  std::vector<Index> final_stride;         // per axis: stride into the last src flat (broadcast)
  std::vector<std::vector<Real>> weights;  // per action: cell-major P_{q->q'}; empty if none
};

class FactoredKernel::Workspace final : public OperatorWorkspace {
 public:
  std::vector<Real> ping, pong, mode_part;
  std::vector<Real> h;  // one action's expectations (optimise, evaluate)
};

}  // namespace reach
