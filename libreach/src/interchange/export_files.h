// SPDX-License-Identifier: Apache-2.0
// The writers of one export's files into a FileSet (atomic_file.h): each file is written whole,
// unnamed, and the caller names them all at once, so that PREFIX.props and the model files
// appear together or not at all.
#pragma once

#include <filesystem>

#include "atomic_file.h"
#include "reach/interchange/labelled_model.h"
#include "reach/interchange/prism_explicit.h"

namespace reach::interchange_detail {

inline std::filesystem::path with_suffix(const std::filesystem::path& prefix, const char* ext) {
  auto p = prefix;
  p += ext;
  return p;
}

/// PREFIX.tra, PREFIX.lab and (with valuations or `write_states_file`) PREFIX.sta.
void write_explicit_files(const LabelledModel& m, const std::filesystem::path& prefix,
                          ExplicitFormat format, bool write_states_file, FileSet& files);
void write_labels_file(const LabelledModel& m, const std::filesystem::path& file,
                       ExplicitFormat format, FileSet& files);
void write_matrix_market_files(const TransitionKernel& k, const std::filesystem::path& matrix,
                               const std::filesystem::path& row_groups, FileSet& files);

}  // namespace reach::interchange_detail
