// SPDX-License-Identifier: Apache-2.0
// Import speed of PRISM's explicit format: a generated MDP of the size (10^6 states, 9
// choices, 3-5 successors: 3.6e7 transitions, about 780 MB of text), read with 1 and 2 threads.
// PRISM 4.10 needs 33.6-48.4 s for such a file on a 2-core machine (its explicit engine).
//
//   build/bench/reach_import_bench [--states N] [--file PATH] [--keep]
//
// Prints the medians of 3 runs each (the file is in the page cache after the first), MB/s, the
// peak resident memory against the kernel's size, and writes nothing but the generated file
// (removed at the end unless --keep). Not a test: the machine is shared and noisy.
#include <sys/resource.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "reach/interchange/prism_explicit.h"

namespace fs = std::filesystem;

namespace {

template <class T>
void append(std::string& out, T v) {
  char tmp[32];
  auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
  out.append(tmp, r.ptr);
}

// Writes n states x 9 choices x 3-5 successors with probabilities that sum to 1 exactly as
// written (shortest round-trip decimals of k / 2^s fractions would be too regular, so the last
// successor takes 1 - the sum of the others, printed with 17 digits).
void generate(const fs::path& path, long n, unsigned seed) {
  std::mt19937_64 g(seed);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write " + path.string());
  std::string buf;
  buf.reserve(1 << 22);
  long rows = 0, entries = 0;
  std::vector<long> target(5);
  std::vector<double> p(5);
  // Count first (the header), then write: the same generator run twice.
  for (int pass = 0; pass < 2; ++pass) {
    g.seed(seed);
    if (pass == 1) {
      buf = std::to_string(n) + " " + std::to_string(rows) + " " + std::to_string(entries) + "\n";
    }
    for (long s = 0; s < n; ++s)
      for (int c = 0; c < 9; ++c) {
        const int succ = 3 + static_cast<int>(g() % 3);
        double sum = 0;
        for (int i = 0; i < succ; ++i) {
          target[i] = (s + 1 + static_cast<long>(g() % 1000) * (i + 1)) % n;
          for (bool repeated = true; repeated;) {
            repeated = false;
            for (int j = 0; j < i; ++j)
              repeated |= target[j] == target[i];
            if (repeated) target[i] = (target[i] + 1) % n;
          }
          if (i + 1 < succ) {
            p[i] = 0.05 + 0.15 * static_cast<double>(g() % 1000) / 1000.0;
            sum += p[i];
          } else {
            p[i] = 1 - sum;
          }
        }
        if (pass == 0) {
          ++rows;
          entries += succ;
          continue;
        }
        for (int i = 0; i < succ; ++i) {
          append(buf, s);
          buf += ' ';
          append(buf, c);
          buf += ' ';
          append(buf, target[i]);
          buf += ' ';
          append(buf, p[i]);
          buf += '\n';
        }
        if (buf.size() > (1u << 22) - 256) {
          std::fwrite(buf.data(), 1, buf.size(), f);
          buf.clear();
        }
      }
  }
  std::fwrite(buf.data(), 1, buf.size(), f);
  std::fclose(f);
}

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

}  // namespace

int main(int argc, char** argv) {
  long n = 1'000'000;
  fs::path file = fs::temp_directory_path() / "reach-import-bench.tra";
  bool keep = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--states") && i + 1 < argc)
      n = std::stol(argv[++i]);
    else if (!std::strcmp(argv[i], "--file") && i + 1 < argc)
      file = argv[++i];
    else if (!std::strcmp(argv[i], "--keep"))
      keep = true;
  }
  if (!fs::exists(file)) {
    std::printf("generating %s (%ld states) ...\n", file.c_str(), n);
    generate(file, n, 42);
  }
  const double mb = static_cast<double>(fs::file_size(file)) / 1e6;
  std::printf("%s: %.0f MB\n", file.c_str(), mb);
  double kernel_mib = 0;
  for (int threads : {1, 2}) {
    std::vector<double> t;
    for (int run = 0; run < 3; ++run) {
      reach::ExplicitImportOptions o;
      o.threads = threads;
      reach::ExplicitImportReport r;
      auto m = reach::read_explicit_model({file}, o, &r);
      t.push_back(r.seconds);
      kernel_mib = static_cast<double>(m.kernel->memory_bytes()) / (1 << 20);
    }
    std::sort(t.begin(), t.end());
    std::printf("threads %d: median %.2f s (runs %.2f %.2f %.2f), %.0f MB/s\n", threads, t[1], t[0],
                t[1], t[2], mb / t[1]);
  }
  std::printf(
      "kernel %.0f MiB; peak resident %.0f MiB (the kernel, one kernel being freed "
      "while the next is read, and a chunk per thread)\n",
      kernel_mib, peak_rss_mib());
  if (!keep) fs::remove(file);
  return 0;
}
