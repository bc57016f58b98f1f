// SPDX-License-Identifier: Apache-2.0
// Scratch files for the tests: one directory per test name and process, and whole-file writes.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace reach::test {

/// <tmp>/reach-NAME-<pid>, created.
inline std::filesystem::path temp_dir(const std::string& name) {
  auto d =
      std::filesystem::temp_directory_path() / ("reach-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

/// Writes `text` to `p` as bytes (no newline translation).
inline void write_file(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

}  // namespace reach::test
