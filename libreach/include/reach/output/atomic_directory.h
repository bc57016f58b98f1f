// SPDX-License-Identifier: Apache-2.0
// An output directory that appears complete or not at all.
//
// Files are written into a hidden staging directory beside the destination; commit() renames it
// into place (replacing an earlier result directory, recognised by its summary.json). If the
// object is destroyed without commit() — an exception, a failed run — the staging directory is
// removed and the destination is untouched.
#pragma once

#include <filesystem>
#include <string>

namespace reach {

class AtomicDirectory {
 public:
  /// Throws IoError if `destination` exists and is not a directory holding summary.json (so a
  /// user's unrelated folder is never replaced), or if the staging directory cannot be made.
  explicit AtomicDirectory(std::filesystem::path destination);
  ~AtomicDirectory();
  AtomicDirectory(const AtomicDirectory&) = delete;
  AtomicDirectory& operator=(const AtomicDirectory&) = delete;

  /// Path of `name` inside the staging directory.
  std::filesystem::path file(const std::string& name) const { return staging_ / name; }
  const std::filesystem::path& destination() const { return destination_; }
  /// Moves the staged files into place. Throws IoError on failure (destination untouched).
  void commit();

 private:
  std::filesystem::path destination_;
  std::filesystem::path staging_;
  bool committed_ = false;
};

}  // namespace reach
