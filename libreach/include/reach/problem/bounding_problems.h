// SPDX-License-Identifier: Apache-2.0
// The two problems whose values bound a grid problem's continuous system (docs/bounds.md): the
// same objective, horizon and direction on the interval abstraction's lower and upper views,
// with the covering functions' minima (lower) and maxima (upper) over each cell. A
// ReachAvoidProblem carries them when a bounds solve was asked for (ReachAvoidProblem::bounds()).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "reach/core/types.h"

namespace reach {

class ReachAvoidProblem;

struct BoundingProblems {
  std::shared_ptr<const ReachAvoidProblem> lower;
  std::shared_ptr<const ReachAvoidProblem> upper;
  std::string abstraction;  ///< "product" or "plain"
  double build_seconds = 0;
  double bytes = 0;             ///< tables (or explicit interval rows)
  std::vector<Index> order;     ///< the product form's contraction order
  Real factor_margin = 0;       ///< widening of each factor end
  Real largest_row_margin = 0;  ///< largest widening of one O-maximisation
  Real largest_rest = 0;        ///< largest tail-and-truncation mass of one factor row
  Real truncation = 0;          ///< factor cells below this were dropped into the rest
};

}  // namespace reach
