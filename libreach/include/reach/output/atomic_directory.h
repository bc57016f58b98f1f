// SPDX-License-Identifier: Apache-2.0
// An output directory that appears complete or not at all, and that never replaces what reach
// did not write.
//
// Files are written into a hidden staging directory ".reach-staging-TOKEN" beside the
// destination (a short name whatever the destination's length); commit() writes the marker
// ".reach-result" listing every entry, then swaps the staging directory into place. An existing
// destination is replaced only when it is empty or its marker names every entry in it (regular
// files only): a summary.json alone, a user's folder or an older reach's result is refused with
// IoError, before anything is deleted. If the object is destroyed without commit() the staging
// directory is removed and the destination is untouched.
//
// A run holds flock(2) on ".reach-staging-TOKEN.lock" for its lifetime; another run removes a
// staging directory only after taking that lock, so a run in another PID namespace or on
// another host sharing the file system is never mistaken for a dead one.
#pragma once

#include <filesystem>
#include <string>

namespace reach {

/// The marker reach writes into each result directory: the entries it wrote.
inline constexpr const char* kResultMarker = ".reach-result";

class AtomicDirectory {
 public:
  /// Throws IoError if `destination` may not be replaced (check_output_directory), or if the
  /// staging directory cannot be made.
  explicit AtomicDirectory(std::filesystem::path destination);
  ~AtomicDirectory();
  AtomicDirectory(const AtomicDirectory&) = delete;
  AtomicDirectory& operator=(const AtomicDirectory&) = delete;

  /// Path of `name` inside the staging directory.
  std::filesystem::path file(const std::string& name) const { return staging_ / name; }
  const std::filesystem::path& destination() const { return destination_; }
  /// Writes the marker and moves the staged files into place. Throws IoError on failure
  /// (destination untouched).
  void commit();

 private:
  std::filesystem::path destination_;
  std::filesystem::path staging_;
  std::filesystem::path lock_path_;
  int lock_fd_ = -1;
  bool committed_ = false;
};

/// Throws IoError naming `destination` and the entries reach did not write, unless it does not
/// exist, is an empty directory, or is a directory whose marker names every entry in it.
/// "res/." is res. Also refused: the current directory or one that contains it (a rename
/// cannot replace it), and a name longer than NAME_MAX or a path longer than PATH_MAX.
void check_output_directory(const std::filesystem::path& destination);

/// True if `path` lies strictly inside `base` once both are resolved (symlinks, "..").
bool is_inside(const std::filesystem::path& path, const std::filesystem::path& base);

/// The directory a spec's "output": {"directory": ...} names. Throws SpecError at
/// /output/directory if its name is too long, or if it is outside the current directory and
/// `allow_outside` is false.
void check_spec_output_directory(const std::filesystem::path& directory,
                                 const std::string& spec_file, bool allow_outside);

}  // namespace reach
