// SPDX-License-Identifier: Apache-2.0
#include "reach/space/product_space.h"

#include <utility>

#include "reach/core/error.h"

namespace reach {

ProductSpace::ProductSpace(std::vector<Index> sizes) : sizes_(std::move(sizes)) {
  strides_.assign(sizes_.size(), 1);
  size_ = 1;
  for (std::size_t j = sizes_.size(); j-- > 0;) {
    REACH_THROW_UNLESS(
        sizes_[j] >= 1, ModelError,
        "product space: factor " << j << " has size " << sizes_[j] << ", expected >= 1");
    strides_[j] = size_;
    REACH_THROW_UNLESS(size_ <= kMaxStates / sizes_[j], ModelError,
                       "product space: more than " << kMaxStates << " elements");
    size_ *= sizes_[j];
  }
}

Index ProductSpace::flat(std::span<const Index> multi) const {
  Index index = 0;
  for (std::size_t j = 0; j < sizes_.size(); ++j)
    index += multi[j] * strides_[j];
  return index;
}

void ProductSpace::unflat(Index flat_index, std::span<Index> multi) const {
  for (std::size_t j = 0; j < sizes_.size(); ++j) {
    multi[j] = flat_index / strides_[j];
    flat_index -= multi[j] * strides_[j];
  }
}

std::vector<Index> ProductSpace::unflat(Index flat_index) const {
  std::vector<Index> multi(sizes_.size());
  unflat(flat_index, multi);
  return multi;
}

}  // namespace reach
