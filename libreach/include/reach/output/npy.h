// SPDX-License-Identifier: Apache-2.0
// Writing and reading NumPy .npy files (format version 1.0, little-endian, C order), so results
// load with numpy.load(). Supported element types: double ('<f8'), uint32 ('<u4'), uint8 ('|u1').
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "reach/core/types.h"

namespace reach {

void write_npy(const std::filesystem::path& path, std::span<const double> data,
               const std::vector<Index>& shape);
void write_npy(const std::filesystem::path& path, std::span<const std::uint32_t> data,
               const std::vector<Index>& shape);
void write_npy(const std::filesystem::path& path, std::span<const std::uint8_t> data,
               const std::vector<Index>& shape);

/// A loaded array of doubles (for tests and tools); throws IoError on other dtypes.
struct NpyArray {
  std::vector<Index> shape;
  std::vector<double> data;
};
NpyArray read_npy_double(const std::filesystem::path& path);

}  // namespace reach
