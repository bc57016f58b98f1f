// SPDX-License-Identifier: Apache-2.0
// The version of this libreach.
#pragma once

#include <string>

namespace reach {

/// The library's version ("0.3.0"), as CMake's project() gives it.
std::string library_version();

}  // namespace reach
