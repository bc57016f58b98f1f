// SPDX-License-Identifier: Apache-2.0
// Kernels as Matrix Market files, for tools that write sparse matrices (scipy.io.mmwrite,
// Eigen's saveMarket, MATLAB's mmwrite): docs/interchange.md.
//
//   KERNEL.mtx   "%%MatrixMarket matrix coordinate real general": one row per choice, one
//                column per state, entries (choice, successor, probability), 1-based
//   GROUPS.mtx   "%%MatrixMarket matrix array integer general", (n+1) x 1: row_group_start,
//                the first choice of each state (0-based, as in the CSR arrays), then #choices
//
// Entries may come in any order (they are sorted); explicit zeros are dropped; a repeated
// (row, column) is refused. Choices must sum to 1 within the tolerance, as for PRISM files.
// Errors are FileFormatErrors with file, line and column.
#pragma once

#include <filesystem>
#include <memory>

#include "reach/interchange/labelled_model.h"
#include "reach/interchange/prism_explicit.h"

namespace reach {

/// Reads a kernel and its row groups; labels from an optional PRISM or Storm .lab.
LabelledModel read_matrix_market_model(const std::filesystem::path& kernel,
                                       const std::filesystem::path& row_groups,
                                       const std::filesystem::path& labels = {},
                                       const ExplicitImportOptions& options = {});

/// Writes the kernel and its row groups as they are (files appear whole or not at all, also
/// when killed: src/interchange/atomic_file.h). Rows that lose mass do not read back: a problem
/// is exported with export_matrix_market (io/prism_export.h), which adds a sink.
void write_matrix_market(const TransitionKernel& kernel, const std::filesystem::path& matrix,
                         const std::filesystem::path& row_groups);

}  // namespace reach
