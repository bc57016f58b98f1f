// The probabilities of one grid axis's cells for a mean and a separable noise, with the axis's
// boundary (absorb, saturate, periodic): the factor P_i(y_i | m_i) that the sparse builder
// multiplies across axes and the factored kernel contracts axis by axis. One function for both,
// so the two kernels agree to rounding.
#pragma once

#include <utility>
#include <vector>

#include "reach/model/grid_model.h"

namespace reach::detail {

using Entry = std::pair<Index, Real>;  // (cell or state, probability)

/// Sorts by index and sums repeated indices.
void sort_and_merge(std::vector<Entry>& list);

/// P(m + w_axis in cell i) for every cell the noise reaches (ascending cells, p > 0).
void axis_distribution(const Axis& ax, Boundary b, const Noise& noise, Index axis, Real m,
                       std::vector<Entry>& out);

}  // namespace reach::detail
