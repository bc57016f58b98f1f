// SPDX-License-Identifier: Apache-2.0
// The machine's memory as the memory guards see it: the least of what MemAvailable, the
// address-space limit (RLIMIT_AS, `ulimit -v`) and the cgroup's limit (v2 memory.max, v1
// memory.limit_in_bytes) leave to this process (issue 30: estimates of 5.7 and 14.9 GB passed
// under a 6 GB cap, then failed with bad_alloc).
#pragma once

#include <string>

namespace reach {

/// Where the sources are read (the defaults are the live system's; tests give a fake root).
struct MemorySources {
  std::string meminfo = "/proc/meminfo";
  std::string self_status = "/proc/self/status";  ///< VmSize: the address space in use
  std::string self_cgroup = "/proc/self/cgroup";
  std::string cgroup_root = "/sys/fs/cgroup";
  /// RLIMIT_AS in bytes; negative: ask getrlimit; 0 or "infinite": no limit.
  double address_space_limit = -1;
};

/// What may still be allocated, and which source limits it.
struct MemoryBudget {
  double bytes = 0;    ///< the least headroom of the sources
  std::string source;  ///< "MemAvailable", "RLIMIT_AS (ulimit -v)" or "cgroup memory.max (FILE)"
};

/// The least headroom of MemAvailable, RLIMIT_AS (limit - VmSize) and every cgroup limit on the
/// process's path (limit - usage + inactive file cache, which the kernel reclaims first).
/// MemAvailable unknown: 8 GiB.
MemoryBudget memory_budget(const MemorySources& sources = {});

/// memory_budget().bytes.
double available_memory_bytes();

/// The limit the guards compare estimates with: 90% of memory_budget(), or `requested` when it
/// is positive (BuildOptions::memory_limit_bytes; source "the memory limit asked for").
MemoryBudget memory_limit(double requested = 0);

/// "5.4 GiB available (limited by RLIMIT_AS (ulimit -v))": for refusals.
std::string describe_memory_limit(const MemoryBudget& limit);

}  // namespace reach
