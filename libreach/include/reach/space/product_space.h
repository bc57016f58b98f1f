// SPDX-License-Identifier: Apache-2.0
// Mixed-radix flattening of a product of finite sets of sizes n_0 x n_1 x ... x n_{d-1}.
//
// Order: row-major (C order), the LAST factor varies fastest:
//   index = ((i_0 * n_1 + i_1) * n_2 + i_2) ...
// so a flat vector reshaped by NumPy with shape (n_0, ..., n_{d-1}) has element [i_0, ...,
// i_{d-1}].
#pragma once

#include <span>
#include <vector>

#include "reach/core/types.h"

namespace reach {

class ProductSpace {
 public:
  ProductSpace() = default;
  /// Throws ModelError if a size is < 1 or the product overflows kMaxStates.
  explicit ProductSpace(std::vector<Index> sizes);

  Index dimension() const { return static_cast<Index>(sizes_.size()); }
  Index size() const { return size_; }
  const std::vector<Index>& sizes() const { return sizes_; }
  /// Distance in flat index between neighbours along factor j.
  Index stride(Index j) const { return strides_[static_cast<std::size_t>(j)]; }

  /// Flat index of a multi-index (no range check).
  Index flat(std::span<const Index> multi) const;
  /// Multi-index of a flat index, written to `multi` (size dimension()).
  void unflat(Index flat_index, std::span<Index> multi) const;
  std::vector<Index> unflat(Index flat_index) const;

 private:
  std::vector<Index> sizes_;
  std::vector<Index> strides_;
  Index size_ = 1;
};

}  // namespace reach
