// SPDX-License-Identifier: Apache-2.0
#include "reach/core/error.h"

#include <utility>

namespace reach {

const ErrorCodeInfo& error_code_info(ErrorCode code) {
  for (const ErrorCodeInfo& info : kErrorCodes)
    if (info.code == code) return info;
  return kErrorCodes[0];
}

namespace {
std::string format_spec_error(const std::string& file, const std::string& pointer,
                              const std::string& message) {
  std::string out = file.empty() ? std::string("<spec>") : file;
  out += ": at ";
  out += pointer.empty() ? std::string("/") : pointer;
  out += ": ";
  out += message;
  return out;
}
}  // namespace

SpecError::SpecError(std::string file, std::string json_pointer, std::string message)
    : Error(ErrorCode::Spec, format_spec_error(file, json_pointer, message)),
      file_(std::move(file)),
      json_pointer_(std::move(json_pointer)),
      detail_(std::move(message)) {}

SpecError::SpecError(std::string what, std::string file, std::string json_pointer,
                     std::string message)
    : Error(ErrorCode::Spec, what),
      file_(std::move(file)),
      json_pointer_(std::move(json_pointer)),
      detail_(std::move(message)) {}

namespace {
std::string format_file_error(const std::string& file, Index line, Index column,
                              const std::string& message) {
  // (Built with a stream: GCC 12 warns falsely (-Wrestrict) on chained string operator+.)
  std::ostringstream out;
  out << file << ':' << line;
  if (column > 0) out << ':' << column;
  out << ": " << message;
  return out.str();
}
}  // namespace

FileFormatError::FileFormatError(std::string file, Index line, Index column, std::string message)
    : SpecError(format_file_error(file, line, column, message), file, "", message),
      line_(line),
      column_(column) {}

}  // namespace reach
