// SPDX-License-Identifier: Apache-2.0
// Camera hardware failed: a lost connection, a timeout, a protocol violation, a device that
// refuses a command. An ExternalError of libreach (exit code 8 of the tools, REACH_ERROR_EXTERNAL
// in C), printed as "device error".
#pragma once

#include <string_view>

#include "reach/core/error.h"

namespace reach::surveillance {

class DeviceError : public ExternalError {
 public:
  using ExternalError::ExternalError;
  std::string_view label() const override { return "device error"; }
};

}  // namespace reach::surveillance
