// SPDX-License-Identifier: Apache-2.0
#include "reach/core/version.h"

namespace reach {

std::string library_version() {
  return REACH_VERSION;
}

}  // namespace reach
