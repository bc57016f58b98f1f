// SPDX-License-Identifier: Apache-2.0
// Internals shared by the explicit-file readers: a file read in ranges, and the .tra reader.
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "reach/core/error.h"
#include "reach/interchange/prism_explicit.h"
#include "reach/json/json_node.h"

namespace reach::detail {

// A file read with pread, in ranges (the .tra is never held whole).
class InputFile {
 public:
  // Regular files only: open() of a FIFO waits for a writer, a device never ends (issue 30).
  explicit InputFile(const std::filesystem::path& path) : path_(path.string()) {
    const RegularFile file = open_regular_file(path, "a model file");
    fd_ = file.fd;
    size_ = static_cast<Index>(file.size);
  }
  ~InputFile() { ::close(fd_); }
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  Index size() const { return size_; }
  const std::string& path() const { return path_; }
  /// Reads [offset, offset + length) (clipped to the file) into `buffer`.
  void read(Index offset, Index length, std::vector<char>& buffer) const {
    length = std::max<Index>(0, std::min(length, size_ - offset));
    buffer.resize(static_cast<std::size_t>(length));
    Index done = 0;
    while (done < length) {
      const ssize_t got =
          ::pread(fd_, buffer.data() + done, static_cast<std::size_t>(length - done),
                  static_cast<off_t>(offset + done));
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) throw IoError("cannot read " + path_ + ": " + std::strerror(errno));
      done += got;
    }
  }

 private:
  std::string path_;
  int fd_ = -1;
  Index size_ = 0;
};

/// Reads a .tra (either dialect) into `model`'s kernel, kind and action names.
void read_transitions_file(const InputFile& file, ExplicitFormat format,
                           const ExplicitImportOptions& options, LabelledModel& model,
                           ExplicitImportReport& report);

}  // namespace reach::detail
