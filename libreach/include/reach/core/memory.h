// SPDX-License-Identifier: Apache-2.0
// The machine's memory as the memory guards see it.
#pragma once

namespace reach {

/// MemAvailable from /proc/meminfo (8 GiB if unknown).
double available_memory_bytes();

}  // namespace reach
