// SPDX-License-Identifier: Apache-2.0
// The memory of explicit copies of a kernel's rows, checked before they are made (issue 30:
// exporting, or solving unbounded, a factored kernel multiplied its rows out and ended in
// bad_alloc; cube3d_factored.json's rows are 2.3e9 entries).
#pragma once

#include <string>

#include "reach/model/kernel_operator.h"

namespace reach {

/// Bytes of one explicit copy of the rows KernelOperator::row gives (a factored kernel's are
/// untruncated): 12 a nonzero and 12 a row. Exact for a stored matrix; for a factored kernel
/// from its factor lengths (every row when there are at most 2^16, else a seeded sample).
double computed_rows_bytes(const KernelOperator& kernel);

/// ModelError "WHAT needs about X GiB ..., more than the Y GiB available (limited by SOURCE)"
/// when `bytes` exceed memory_limit(limit) (core/memory.h).
void refuse_above_memory_limit(double bytes, const std::string& what, double limit = 0);

}  // namespace reach
