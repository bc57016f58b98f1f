// SPDX-License-Identifier: Apache-2.0
// Export files that appear whole or not at all, even when the process is killed at any moment
// or the disk fills up (issue 30: a killed `reach export` left PREFIX.tra.part).
//
// The data goes to an unnamed file (O_TMPFILE) in the target's directory, which the kernel
// deletes when its writer dies. commit() links it under a hidden name ".reach-tmp-<16 hex>" (short
// whatever NAME's length: ".NAME.reach-tmp-R" passed 255 bytes for long names) and renames that
// over NAME. Where O_TMPFILE is missing (some network file systems, no /proc),
// the hidden name is created first. The hidden file is flock()ed by its writer from creation to
// rename, so the next export into the directory removes a leftover one only once its lock is free:
// the kernel releases a flock when its holder dies, also across PID namespaces, so a free lock
// proves the writer is gone. A failed write (ENOSPC, EFBIG, EIO) throws IoError, and the old
// NAME is left as it was. The files of one export are checked (check_target) before any is
// written and all are written before any is renamed (FileSet), so a failure before the renames
// leaves every old file.
#pragma once

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "reach/core/error.h"

namespace reach::interchange_detail {

inline constexpr std::string_view kHiddenPrefix = ".reach-tmp-";

inline std::string legacy_hidden_prefix(const std::filesystem::path& target) {
  return "." + target.filename().string() + ".reach-tmp-";
}

inline std::filesystem::path directory_of(const std::filesystem::path& target) {
  return target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
}

/// Refuses a target that cannot be written, before any file of its set is: a directory in the
/// way, or a name longer than the file system allows.
inline void check_target(const std::filesystem::path& target) {
  std::error_code ec;
  if (std::filesystem::is_directory(target, ec))
    throw IoError("cannot write " + target.string() + ": it is a directory");
  const long limit = ::pathconf(directory_of(target).c_str(), _PC_NAME_MAX);
  const std::size_t length = target.filename().string().size();
  if (length > static_cast<std::size_t>(limit > 0 ? limit : NAME_MAX))
    throw IoError("cannot write " + target.string() + ": File name too long (" +
                  std::to_string(length) + " bytes, the limit is " +
                  std::to_string(limit > 0 ? limit : NAME_MAX) + ")");
}

/// Removes the hidden files of writers in `target`'s directory that are gone (their flock is
/// free; also the longer names of earlier versions).
inline void remove_stale_temporaries(const std::filesystem::path& target) {
  const std::string legacy = legacy_hidden_prefix(target);
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(directory_of(target), ec)) {
    const std::string name = e.path().filename().string();
    if (name.compare(0, kHiddenPrefix.size(), kHiddenPrefix) != 0 &&
        name.compare(0, legacy.size(), legacy) != 0)
      continue;
    const int fd = ::open(e.path().c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) continue;
    struct stat held {
    }, named{};
    // Locked: its writer runs. Unlocked and still the same file under the name: remove it.
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0 && ::fstat(fd, &held) == 0 &&
        ::lstat(e.path().c_str(), &named) == 0 && held.st_ino == named.st_ino &&
        held.st_dev == named.st_dev)
      ::unlink(e.path().c_str());
    ::close(fd);
  }
}

class AtomicFile {
 public:
  /// `unnamed` = false takes the fallback (a hidden name from the start), for the tests.
  explicit AtomicFile(std::filesystem::path path, bool unnamed = true) : path_(std::move(path)) {
    check_target(path_);
    remove_stale_temporaries(path_);
    const std::filesystem::path dir = directory_of(path_);
#ifdef O_TMPFILE
    if (unnamed && ::access("/proc/self/fd", X_OK) == 0)
      fd_ = ::open(dir.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0666);
#endif
    if (fd_ >= 0) {
      ::flock(fd_, LOCK_EX);  // unnamed: nobody else can hold it
      return;
    }
    for (int attempt = 0; attempt < 100 && fd_ < 0; ++attempt)
      open_hidden(dir);
    if (fd_ < 0) fail("cannot create a file in " + dir.string());
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile() {
    if (!committed_ && !hidden_.empty()) ::unlink(hidden_.c_str());
    if (fd_ >= 0) ::close(fd_);
  }

  void write(std::string_view data) {
    while (!data.empty()) {
      const ssize_t n = ::write(fd_, data.data(), data.size());
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) fail("cannot write " + path_.string());
      data.remove_prefix(static_cast<std::size_t>(n));
    }
  }
  /// Flushes to the disk: a full disk on a file system that reports it late is caught here.
  void finish() {
    if (::fsync(fd_) != 0 && errno != EINVAL) fail("cannot write " + path_.string());
  }
  /// Gives the file its name, replacing an older file in one step.
  void commit() {
    if (hidden_.empty()) link_hidden();
    if (::rename(hidden_.c_str(), path_.c_str()) != 0) fail("cannot rename to " + path_.string());
    committed_ = true;
    ::close(fd_);
    fd_ = -1;
  }
  const std::filesystem::path& path() const {
    return path_;
  }

 private:
  [[noreturn]] static void fail(const std::string& what) {
    throw IoError(what + ": " + std::strerror(errno));
  }
  std::filesystem::path hidden_name(const std::filesystem::path& dir) const {
    static thread_local std::mt19937_64 random{std::random_device{}() ^
                                               static_cast<unsigned long long>(::getpid())};
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(random()));
    return dir / (std::string(kHiddenPrefix) + hex);
  }
  void open_hidden(const std::filesystem::path& dir) {
    const auto name = hidden_name(dir);
    const int fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) {
      if (errno != EEXIST) fail("cannot create " + name.string());
      return;
    }
    // Another writer may have found it unlocked before the lock and removed it: then retry.
    struct stat held {
    }, named{};
    if (::flock(fd, LOCK_EX) != 0 || ::fstat(fd, &held) != 0 ||
        ::lstat(name.c_str(), &named) != 0 || held.st_ino != named.st_ino || held.st_nlink == 0) {
      ::close(fd);
      return;
    }
    fd_ = fd;
    hidden_ = name;
  }
  void link_hidden() {
    const std::string proc = "/proc/self/fd/" + std::to_string(fd_);
    for (int attempt = 0; attempt < 100; ++attempt) {
      const auto name = hidden_name(directory_of(path_));
      if (::linkat(AT_FDCWD, proc.c_str(), AT_FDCWD, name.c_str(), AT_SYMLINK_FOLLOW) == 0) {
        hidden_ = name;
        return;
      }
      if (errno != EEXIST) fail("cannot name the file written for " + path_.string());
    }
    fail("cannot name the file written for " + path_.string());
  }

  std::filesystem::path path_, hidden_;
  int fd_ = -1;
  bool committed_ = false;
};

/// The files of one export: each written whole (unnamed) before commit() names them all.
class FileSet {
 public:
  /// Checks every target first: a failure leaves every old file as it was.
  explicit FileSet(const std::vector<std::filesystem::path>& targets) {
    for (const auto& t : targets)
      check_target(t);
  }
  AtomicFile& add(const std::filesystem::path& path) {
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
    files_.push_back(std::make_unique<AtomicFile>(path));
    return *files_.back();
  }
  /// Names them all, in the order added; returns their paths.
  std::vector<std::filesystem::path> commit() {
    std::vector<std::filesystem::path> out;
    for (auto& f : files_) {
      f->commit();
      out.push_back(f->path());
    }
    return out;
  }

 private:
  std::vector<std::unique_ptr<AtomicFile>> files_;
};

}  // namespace reach::interchange_detail
