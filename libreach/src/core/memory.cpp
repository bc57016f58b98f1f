// SPDX-License-Identifier: Apache-2.0
#include "reach/core/memory.h"

#include <fstream>
#include <string>

namespace reach {

double available_memory_bytes() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key, unit;
  double value = 0;
  while (meminfo >> key >> value >> unit)
    if (key == "MemAvailable:") return value * 1024.0;
  return 8.0 * 1024 * 1024 * 1024;
}

}  // namespace reach
