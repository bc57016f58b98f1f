// SPDX-License-Identifier: Apache-2.0
// Error hierarchy of libreach. Every error message names the offending value(s), and every
// error carries its code: one table (kErrorCodes) maps codes to the `reach` command's exit codes,
// the C API's statuses and the label printed before the message, so the three front ends agree.
//
// reach::Error               base; what() is the full message, code() its ErrorCode
//   SpecError                a problem file is wrong: file, JSON pointer, what was expected
//     FileFormatError        a model file (PRISM .tra/.lab/.sta, Matrix Market) is wrong: file,
//                            line, column, what was expected
//   ModelError               a model violates a mathematical requirement (row sum > 1, p_K > p_K')
//   UnsupportedError         a solver or feature cannot handle the given problem
//   PluginError              a plugin failed to load or register
//   IoError                  a file could not be read or written
//   ArgumentError            a function's arguments do not fit together (a caller's bug)
//   ExternalError            a system outside libreach failed (a plugin's device or service);
//                            plugins derive their own (the surveillance plugin's DeviceError)
//
// REACH_THROW_UNLESS(cond, Type, message << values) throws Type with the streamed message.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "reach/core/types.h"

namespace reach {

/// What kind of failure an error is. The values are the C API's statuses (reach.h) and the
/// `reach` command's exit codes (docs/cli.md).
enum class ErrorCode : int {
  Internal = 1,         ///< a bug: please report it
  InvalidArgument = 2,  ///< an API argument (C) or a command line (usage) is wrong
  Spec = 3,
  Model = 4,
  Unsupported = 5,
  Io = 6,
  Plugin = 7,
  External = 8,
  Cancelled = 9,
  OutOfMemory = 10,
};

struct ErrorCodeInfo {
  ErrorCode code;
  std::string_view status_name;  ///< the C status, "REACH_ERROR_SPEC"
  std::string_view label;        ///< printed before the message: "spec error"
  int exit_code;                 ///< of the `reach` command
};

/// The one table of error codes.
inline constexpr ErrorCodeInfo kErrorCodes[] = {
    {ErrorCode::Internal, "REACH_ERROR_INTERNAL", "internal error", 1},
    {ErrorCode::InvalidArgument, "REACH_ERROR_INVALID_ARGUMENT", "invalid argument", 2},
    {ErrorCode::Spec, "REACH_ERROR_SPEC", "spec error", 3},
    {ErrorCode::Model, "REACH_ERROR_MODEL", "model error", 4},
    {ErrorCode::Unsupported, "REACH_ERROR_UNSUPPORTED", "unsupported", 5},
    {ErrorCode::Io, "REACH_ERROR_IO", "I/O error", 6},
    {ErrorCode::Plugin, "REACH_ERROR_PLUGIN", "plugin error", 7},
    {ErrorCode::External, "REACH_ERROR_EXTERNAL", "external error", 8},
    {ErrorCode::Cancelled, "REACH_ERROR_CANCELLED", "cancelled", 9},
    {ErrorCode::OutOfMemory, "REACH_ERROR_OUT_OF_MEMORY", "out of memory", 10},
};
const ErrorCodeInfo& error_code_info(ErrorCode code);

class Error : public std::runtime_error {
 public:
  Error(ErrorCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ErrorCode code() const { return code_; }
  /// The label the front ends print before the message ("spec error"); subclasses outside the
  /// core may name themselves ("device error").
  virtual std::string_view label() const { return error_code_info(code_).label; }

 private:
  ErrorCode code_;
};

class ModelError : public Error {
 public:
  explicit ModelError(const std::string& message) : Error(ErrorCode::Model, message) {}
};

class UnsupportedError : public Error {
 public:
  explicit UnsupportedError(const std::string& message) : Error(ErrorCode::Unsupported, message) {}
};

class PluginError : public Error {
 public:
  explicit PluginError(const std::string& message) : Error(ErrorCode::Plugin, message) {}
};

class IoError : public Error {
 public:
  explicit IoError(const std::string& message) : Error(ErrorCode::Io, message) {}
  std::string_view label() const override { return ""; }  // the message says what failed
};

/// A function was called with arguments that do not fit together (sizes, ranges): a bug of the
/// caller, reported with the values.
class ArgumentError : public Error {
 public:
  explicit ArgumentError(const std::string& message) : Error(ErrorCode::InvalidArgument, message) {}
};

/// A system outside libreach failed: a device, a service. Plugins derive their own kinds.
class ExternalError : public Error {
 public:
  explicit ExternalError(const std::string& message) : Error(ErrorCode::External, message) {}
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
