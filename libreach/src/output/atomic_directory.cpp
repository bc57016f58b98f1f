// SPDX-License-Identifier: Apache-2.0
#include "reach/output/atomic_directory.h"

#include <fcntl.h>
#include <limits.h>  // PATH_MAX
#include <stdio.h>   // renameat2, RENAME_EXCHANGE
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <system_error>
#include <utility>
#include <vector>

#include "reach/core/error.h"

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kStagingPrefix = ".reach-staging-";
constexpr std::string_view kLockSuffix = ".lock";
constexpr std::string_view kMarkerHeader =
    "# reach result directory: reach wrote each entry listed below, and replaces this directory "
    "only while it holds nothing else (docs/cli.md)";

fs::path without_trailing_slash(fs::path p) {
  return p.filename().empty() && p.has_parent_path() ? p.parent_path() : p;
}

// "res/." and "res/./" name res: without this the staging directory, made beside the
// destination, was made inside it and then listed as an entry reach did not write (issue 30).
// A final ".." is resolved, since the directory it names is not the lexical parent's child.
fs::path normalized_destination(const fs::path& destination) {
  fs::path p = destination;
  while (p.has_parent_path() && (p.filename().empty() || p.filename() == "."))
    p = p.parent_path();
  if (p.filename() == "..") {
    std::error_code ec;
    const fs::path resolved = fs::weakly_canonical(fs::absolute(p), ec);
    if (!ec) return resolved;
  }
  return p;
}

std::string abbreviated(const std::string& name) {
  return name.size() <= 40 ? name : name.substr(0, 32) + "...";
}

// Names longer than the file system takes fail in the first system call with ENAMETOOLONG;
// they are refused by their length instead, before any work (issue 30: it was exit 1).
std::string name_problem(const fs::path& path) {
  fs::path existing = fs::path(path).remove_filename();
  std::error_code ec;
  while (!existing.empty() && !fs::is_directory(existing, ec))
    existing = existing.has_parent_path() && existing.parent_path() != existing
                   ? existing.parent_path()
                   : fs::path();
  const long limit = ::pathconf(existing.empty() ? "." : existing.c_str(), _PC_NAME_MAX);
  const std::size_t name_max = limit > 0 ? static_cast<std::size_t>(limit) : 255;
  for (const fs::path& part : path) {
    const std::string name = part.string();
    if (name.size() > name_max)
      return "a name in it is " + std::to_string(name.size()) + " bytes long, more than the " +
             std::to_string(name_max) + " the file system allows for one name ('" +
             abbreviated(name) + "')";
  }
  if (path.string().size() >= PATH_MAX)
    return "it is " + std::to_string(path.string().size()) + " bytes long, more than PATH_MAX (" +
           std::to_string(PATH_MAX - 1) + ")";
  return "";
}

fs::path parent_of(const fs::path& p) {
  return p.parent_path().empty() ? fs::path(".") : p.parent_path();
}

// 64 random bits in hex: the staging name's length does not depend on the destination's.
std::string token() {
  std::random_device rd;
  const unsigned long long v = (static_cast<unsigned long long>(rd()) << 32) ^ rd();
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", v);
  return buf;
}

// The names the marker of `dir` lists; nullopt-like false if there is no valid marker.
bool read_marker(const fs::path& dir, std::set<std::string>& names) {
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(dir / reach::kResultMarker, ec))) return false;
  std::ifstream in(dir / reach::kResultMarker);
  std::string line;
  if (!std::getline(in, line) || line.rfind(kMarkerHeader.substr(0, 24), 0) != 0) return false;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') names.insert(line);
  return true;
}

std::string kind_note(fs::file_type t) {
  switch (t) {
    case fs::file_type::regular:
      return "";
    case fs::file_type::directory:
      return " (a directory)";
    case fs::file_type::symlink:
      return " (a symbolic link)";
    default:
      return " (not a regular file)";
  }
}

// Staging directories whose lock can be taken belong to runs that ended (killed while
// writing): they are removed so that they do not pile up. A lock that is held, or that cannot
// be taken at all, means the directory is left alone.
void remove_abandoned_staging(const fs::path& parent) {
  std::error_code ec;
  std::vector<fs::path> locks;
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string f = e.path().filename().string();
    if (f.rfind(kStagingPrefix, 0) == 0 && f.size() > kLockSuffix.size() &&
        f.compare(f.size() - kLockSuffix.size(), kLockSuffix.size(), kLockSuffix) == 0)
      locks.push_back(e.path());
  }
  for (const fs::path& lock : locks) {
    const int fd = ::open(lock.c_str(), O_RDWR | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      fs::path staging = lock;
      staging.replace_extension();  // drops ".lock"
      fs::remove_all(staging, ec);
      fs::path old = staging;
      old += ".old";
      fs::remove_all(old, ec);
      ::unlink(lock.c_str());
    }
    ::close(fd);
  }
}

void write_marker(const fs::path& staging) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(staging))
    names.insert(e.path().filename().string());
  names.erase(reach::kResultMarker);
  std::ofstream out(staging / reach::kResultMarker);
  out << kMarkerHeader << "\n";
  for (const auto& n : names)
    out << n << "\n";
  out.close();
  REACH_THROW_UNLESS(out, reach::IoError,
                     "writing " << staging / reach::kResultMarker << " failed");
}

// A result directory is replaced as a whole by a rename. The directory reach runs in cannot
// be: the rename would leave the shell in a deleted directory (-o . in an empty directory, or
// the current directory by its path), and a directory that holds it is never reach's alone.
void refuse_current_directory(const fs::path& dest) {
  std::error_code ec;
  const fs::path here = fs::current_path(ec);
  if (ec) return;
  const bool is_here = fs::equivalent(dest, here, ec);
  REACH_THROW_UNLESS(!is_here, reach::IoError,
                     "refusing to replace " << dest
                                            << ": it is the current directory, and reach "
                                               "replaces a result directory as a whole by "
                                               "renaming a new one into its place; give a "
                                               "directory below it (-o results)");
  REACH_THROW_UNLESS(!reach::is_inside(here, dest), reach::IoError,
                     "refusing to replace " << dest << ": it contains the current directory "
                                            << here << "; give a directory below it (-o results)");
}

}  // namespace

namespace reach {

void check_output_directory(const fs::path& destination) {
  const fs::path dest = normalized_destination(destination);
  const std::string too_long = name_problem(dest);
  REACH_THROW_UNLESS(
      too_long.empty(), IoError,
      "cannot write results to " << fs::path(abbreviated(dest.string())) << ": " << too_long);
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(dest, ec);
  const bool absent =
      ec == std::errc::no_such_file_or_directory || ec == std::errc::not_a_directory;
  REACH_THROW_UNLESS(!ec || absent, IoError,
                     "cannot write results to " << dest << ": " << ec.message());
  if (absent || !fs::exists(st)) return;
  REACH_THROW_UNLESS(!fs::is_symlink(st), IoError,
                     "refusing to replace " << dest
                                            << ": it is a symbolic link; reach replaces only a "
                                               "directory it wrote (give that directory)");
  REACH_THROW_UNLESS(fs::is_directory(st), IoError,
                     "refusing to replace " << dest << ": it exists and is not a directory");
  refuse_current_directory(dest);
  std::set<std::string> written;
  const bool marked = read_marker(dest, written);
  std::vector<std::string> foreign;
  for (const auto& e : fs::directory_iterator(dest, ec)) {
    const std::string name = e.path().filename().string();
    const fs::file_type t = e.symlink_status(ec).type();
    if (marked && name == kResultMarker) continue;
    if (written.count(name) && t == fs::file_type::regular) continue;
    foreign.push_back(name + (name.rfind(kStagingPrefix, 0) == 0
                                  ? " (another reach run's staging entry; remove it if no reach "
                                    "is running)"
                                  : kind_note(t)));
  }
  REACH_THROW_UNLESS(!ec, IoError, "cannot list " << dest << ": " << ec.message());
  if (foreign.empty()) return;
  std::sort(foreign.begin(), foreign.end());
  std::ostringstream list;
  for (std::size_t i = 0; i < foreign.size() && i < 10; ++i)
    list << (i ? ", " : "") << foreign[i];
  if (foreign.size() > 10) list << " and " << foreign.size() - 10 << " more";
  REACH_THROW(IoError, "refusing to replace "
                           << dest << ": reach did not write: " << list.str()
                           << (marked ? ""
                                      : " (it has no .reach-result marker, so it is not a result "
                                        "directory of this reach; a summary.json alone is not "
                                        "one)")
                           << "; move them away or choose another directory");
}

bool is_inside(const fs::path& path, const fs::path& base) {
  std::error_code ec;
  const fs::path p = without_trailing_slash(fs::weakly_canonical(fs::absolute(path), ec));
  if (ec) return false;
  const fs::path b = without_trailing_slash(fs::weakly_canonical(fs::absolute(base), ec));
  if (ec) return false;
  auto [bi, pi] = std::mismatch(b.begin(), b.end(), p.begin(), p.end());
  return bi == b.end() && pi != p.end();
}

void check_spec_output_directory(const fs::path& directory, const std::string& spec_file,
                                 bool allow_outside) {
  const std::string too_long = name_problem(normalized_destination(directory));
  if (!too_long.empty())
    throw SpecError(spec_file, "/output/directory",
                    "the output directory " + fs::path(abbreviated(directory.string())).string() +
                        " is too long: " + too_long);
  if (allow_outside) return;
  std::error_code ec;
  const fs::path here = fs::current_path(ec);
  if (!ec && is_inside(directory, here)) return;
  // "." and its spellings: check_output_directory refuses them with the reason (exit 6).
  if (!ec && fs::equivalent(normalized_destination(directory), here, ec)) return;
  std::ostringstream m;
  m << "the output directory " << directory << " is not inside the current directory " << here
    << " (a spec may not choose where results go outside it: an absolute path, a '..' escape "
       "or a symbolic link out); run reach where the results belong, give -o DIR, or pass "
       "--allow-output-outside";
  throw SpecError(spec_file, "/output/directory", m.str());
}

AtomicDirectory::AtomicDirectory(fs::path destination)
    : destination_(normalized_destination(destination)) {
  check_output_directory(destination_);
  const fs::path parent = parent_of(destination_);
  std::error_code ec;
  fs::create_directories(parent, ec);
  REACH_THROW_UNLESS(!ec, IoError, "cannot create " << parent << ": " << ec.message());
  remove_abandoned_staging(parent);
  // The lock is taken before the staging directory exists, so no one can see the directory
  // unlocked; a name whose lock another run's cleanup holds is given up for a new one.
  for (int attempt = 0; attempt < 16 && lock_fd_ < 0; ++attempt) {
    std::string name(kStagingPrefix);
    name.append(token());
    fs::path lock = parent / name;
    lock += kLockSuffix;
    const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0 && errno == EEXIST) continue;
    REACH_THROW_UNLESS(fd >= 0, IoError, "cannot create " << lock << ": " << std::strerror(errno));
    // A file system without locks: go on unlocked; cleanups cannot take the lock either.
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK) {
      ::close(fd);
      continue;
    }
    lock_fd_ = fd;
    lock_path_ = lock;
    staging_ = parent / name;
  }
  REACH_THROW_UNLESS(lock_fd_ >= 0, IoError, "cannot lock a staging directory in " << parent);
  fs::create_directory(staging_, ec);
  if (ec) {
    ::unlink(lock_path_.c_str());
    ::close(lock_fd_);
    lock_fd_ = -1;
    REACH_THROW(IoError, "cannot create " << staging_ << ": " << ec.message());
  }
}

AtomicDirectory::~AtomicDirectory() {
  std::error_code ec;
  if (!committed_) fs::remove_all(staging_, ec);
  if (lock_fd_ >= 0) {
    ::unlink(lock_path_.c_str());
    ::close(lock_fd_);
  }
}

void AtomicDirectory::commit() {
  write_marker(staging_);
  // Checked again: the destination may have changed while the results were computed.
  check_output_directory(destination_);
  std::error_code ec;
  if (fs::exists(destination_)) {
    // Swap the new results and the old in one step, so that a process killed at any moment
    // leaves either the old or the new results in place, never neither.
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, destination_.c_str(), RENAME_EXCHANGE) ==
        0) {
      committed_ = true;
      fs::remove_all(staging_, ec);  // now holds the old results
      return;
    }
    // A file system without RENAME_EXCHANGE: move the old aside, then the new in.
    fs::path old = staging_;
    old += ".old";
    fs::rename(destination_, old, ec);
    REACH_THROW_UNLESS(!ec, IoError, "cannot move aside " << destination_ << ": " << ec.message());
    fs::rename(staging_, destination_, ec);
    if (ec) {
      std::error_code ignored;
      fs::rename(old, destination_, ignored);  // put the old result back
      REACH_THROW(IoError, "cannot move results into " << destination_ << ": " << ec.message());
    }
    committed_ = true;
    fs::remove_all(old, ec);
    return;
  }
  fs::rename(staging_, destination_, ec);
  REACH_THROW_UNLESS(!ec, IoError,
                     "cannot move results into " << destination_ << ": " << ec.message());
  committed_ = true;
}

}  // namespace reach
