// SPDX-License-Identifier: Apache-2.0
#include "reach/output/atomic_directory.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>  // renameat2, RENAME_EXCHANGE
#include <unistd.h>

#include <cerrno>
#include <cstdlib>

#include <random>
#include <system_error>
#include <utility>

#include "reach/core/error.h"

namespace fs = std::filesystem;

namespace {

// Staging directories ".NAME.partial-PID-N" of processes that no longer run (killed while
// writing) are removed, so that they do not pile up.
void remove_abandoned_staging(const fs::path& parent, const std::string& name) {
  const std::string prefix = "." + name + ".partial-";
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string f = e.path().filename().string();
    if (f.rfind(prefix, 0) != 0) continue;
    const std::string rest = f.substr(prefix.size());
    const auto dash = rest.find('-');
    if (dash == std::string::npos) continue;
    const long pid = std::strtol(rest.substr(0, dash).c_str(), nullptr, 10);
    if (pid <= 0 || (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH))
      fs::remove_all(e.path(), ec);
  }
}

}  // namespace

namespace reach {

AtomicDirectory::AtomicDirectory(fs::path destination) : destination_(std::move(destination)) {
  if (destination_.filename().empty()) destination_ = destination_.parent_path();
  std::error_code ec;
  if (fs::exists(destination_, ec)) {
    REACH_THROW_UNLESS(
        fs::is_directory(destination_) &&
            (fs::is_empty(destination_) || fs::exists(destination_ / "summary.json")),
        IoError,
        "refusing to replace " << destination_
                               << ": it exists and is not a reach result directory "
                                  "(no summary.json)");
  }
  fs::path parent = destination_.parent_path().empty() ? fs::path(".") : destination_.parent_path();
  fs::create_directories(parent, ec);
  REACH_THROW_UNLESS(!ec, IoError, "cannot create " << parent << ": " << ec.message());
  remove_abandoned_staging(parent, destination_.filename().string());
  std::random_device rd;
  // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on a chain of string operator+.
  std::string name(".");
  name.append(destination_.filename().string());
  name.append(".partial-");
  name.append(std::to_string(::getpid()));
  name.append("-");
  name.append(std::to_string(rd()));
  staging_ = parent / name;
  fs::create_directory(staging_, ec);
  REACH_THROW_UNLESS(!ec, IoError, "cannot create " << staging_ << ": " << ec.message());
}

AtomicDirectory::~AtomicDirectory() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void AtomicDirectory::commit() {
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
