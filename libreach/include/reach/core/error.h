// Error hierarchy of libreach. Every error message names the offending value(s).
//
// reach::Error               base; what() is the full message
//   SpecError                a problem file is wrong: file, JSON pointer, what was expected
//     FileFormatError        a model file (PRISM .tra/.lab/.sta, Matrix Market) is wrong: file,
//                            line, column, what was expected
//   ModelError               a model violates a mathematical requirement (row sum > 1, p_K > p_K')
//   UnsupportedError         a solver or feature cannot handle the given problem
//   PluginError              a plugin failed to load or register
//   DeviceError              camera hardware failed
//   IoError                  a file could not be read or written
//
// REACH_THROW_UNLESS(cond, Type, message << values) throws Type with the streamed message.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

#include "reach/core/types.h"

namespace reach {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

class ModelError : public Error {
 public:
  using Error::Error;
};

class UnsupportedError : public Error {
 public:
  using Error::Error;
};

class PluginError : public Error {
 public:
  using Error::Error;
};

class DeviceError : public Error {
 public:
  using Error::Error;
};

class IoError : public Error {
 public:
  using Error::Error;
};

/// A malformed problem specification. what() reads "FILE: at POINTER: MESSAGE".
class SpecError : public Error {
 public:
  SpecError(std::string file, std::string json_pointer, std::string message);

  const std::string& file() const { return file_; }
  const std::string& json_pointer() const { return json_pointer_; }
  /// The message without file and pointer (what was expected, what was found).
  const std::string& detail() const { return detail_; }

 protected:
  /// For subclasses that place the error otherwise (what() is `what`).
  SpecError(std::string what, std::string file, std::string json_pointer, std::string message);

 private:
  std::string file_;
  std::string json_pointer_;
  std::string detail_;
};

/// A malformed model file. what() reads "FILE:LINE:COLUMN: MESSAGE" (the compiler convention);
/// json_pointer() is empty. Line and column count from 1; column 0 means the whole line.
class FileFormatError : public SpecError {
 public:
  FileFormatError(std::string file, Index line, Index column, std::string message);
  Index line() const { return line_; }
  Index column() const { return column_; }

 private:
  Index line_;
  Index column_;
};

}  // namespace reach

#define REACH_THROW(Type, stream_expr)       \
  do {                                       \
    std::ostringstream reach_throw_message_; \
    reach_throw_message_ << stream_expr;     \
    throw Type(reach_throw_message_.str());  \
  } while (false)

#define REACH_THROW_UNLESS(cond, Type, stream_expr) \
  do {                                              \
    if (!(cond)) REACH_THROW(Type, stream_expr);    \
  } while (false)
