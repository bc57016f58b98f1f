// SPDX-License-Identifier: Apache-2.0
#include "reach/core/memory.h"

#include <sys/resource.h>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

namespace reach {

namespace {

constexpr double kUnlimited = std::numeric_limits<double>::infinity();

// "Key: value kB" from a /proc file, in bytes (-1 if absent).
double proc_kib(const std::string& file, const std::string& key) {
  std::ifstream in(file);
  std::string line, k;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    double value = 0;
    if (fields >> k >> value && k == key) return value * 1024.0;
  }
  return -1;
}

// A cgroup file's single number ("max" and absurd v1 values: unlimited; absent: -1).
double cgroup_number(const std::string& file) {
  std::ifstream in(file);
  std::string word;
  if (!(in >> word)) return -1;
  if (word == "max") return kUnlimited;
  try {
    const double v = std::stod(word);
    return v >= 0x1p62 ? kUnlimited : v;  // v1 writes 2^63 rounded down to a page
  } catch (const std::exception&) {
    return -1;
  }
}

// The page cache the kernel reclaims before it fails an allocation (memory.stat).
double inactive_file(const std::string& stat_file, const std::string& key) {
  std::ifstream in(stat_file);
  std::string k;
  double v = 0;
  while (in >> k >> v)
    if (k == key) return v;
  return 0;
}

void consider(MemoryBudget& b, double headroom, const std::string& source) {
  if (headroom < b.bytes) b = {std::max(0.0, headroom), source};
}

// Every level of the process's cgroup path, deepest first, then the mount root (inside a
// container the path is the host's while the root is the container's own cgroup).
void consider_cgroups(MemoryBudget& b, const MemorySources& s) {
  std::ifstream in(s.self_cgroup);
  std::string line;
  while (std::getline(in, line)) {
    const auto c1 = line.find(':'), c2 = line.find(':', c1 + 1);
    if (c1 == std::string::npos || c2 == std::string::npos) continue;
    const std::string controllers = line.substr(c1 + 1, c2 - c1 - 1);
    std::string path = line.substr(c2 + 1);
    const bool v2 = line.compare(0, c1, "0") == 0 && controllers.empty();
    const bool v1 = controllers.find("memory") != std::string::npos;
    if (!v2 && !v1) continue;
    const std::string dir = s.cgroup_root + (v1 ? "/memory" : "");
    const std::string limit_name = v1 ? "/memory.limit_in_bytes" : "/memory.max";
    const std::string usage_name = v1 ? "/memory.usage_in_bytes" : "/memory.current";
    const std::string cache_key = v1 ? "total_inactive_file" : "inactive_file";
    while (true) {
      const std::string at = dir + (path == "/" ? "" : path);
      const double limit = cgroup_number(at + limit_name);
      if (limit >= 0 && limit < kUnlimited) {
        const double usage = std::max(0.0, cgroup_number(at + usage_name));
        const double cache = inactive_file(at + "/memory.stat", cache_key);
        consider(b, limit - usage + std::min(cache, usage),
                 std::string(v1 ? "cgroup memory.limit_in_bytes (" : "cgroup memory.max (") + at +
                     limit_name + ")");
      }
      if (path.empty() || path == "/") break;
      const auto slash = path.rfind('/');
      path = slash == 0 ? "/" : path.substr(0, slash);
    }
  }
}

double address_space_limit(const MemorySources& s) {
  if (s.address_space_limit >= 0) return s.address_space_limit > 0 ? s.address_space_limit : -1;
  rlimit r{};
  if (getrlimit(RLIMIT_AS, &r) != 0 || r.rlim_cur == RLIM_INFINITY) return -1;
  return static_cast<double>(r.rlim_cur);
}

}  // namespace

MemoryBudget memory_budget(const MemorySources& s) {
  MemoryBudget b{kUnlimited, ""};
  const double available = proc_kib(s.meminfo, "MemAvailable:");
  consider(b, available >= 0 ? available : 8.0 * (1 << 30), "MemAvailable");
  if (const double as = address_space_limit(s); as > 0)
    consider(b, as - std::max(0.0, proc_kib(s.self_status, "VmSize:")), "RLIMIT_AS (ulimit -v)");
  consider_cgroups(b, s);
  return b;
}

double available_memory_bytes() {
  return memory_budget().bytes;
}

MemoryBudget memory_limit(double requested) {
  if (requested > 0) return {requested, "the memory limit asked for"};
  MemoryBudget b = memory_budget();
  b.bytes *= 0.9;
  return b;
}

std::string describe_memory_limit(const MemoryBudget& limit) {
  std::ostringstream s;
  s << std::setprecision(3) << limit.bytes / (1 << 30) << " GiB available (limited by "
    << limit.source << ")";
  return s.str();
}

}  // namespace reach
