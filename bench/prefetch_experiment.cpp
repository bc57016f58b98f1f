// The prefetching variants docs/performance.md reports (and the sweep does not use): the plain
// fused loop over the bench MDPs (10^6 states, 9 choices of 4 successors, uniform or within
// +-60), without prefetch, prefetching the successors of the state 4 or 8 ahead, or the
// successor 48 entries ahead. Medians of 7 interleaved runs of 9 steps.
//
//   build/bench/reach_prefetch_experiment
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <random>
#include <utility>
#include <vector>

namespace {

struct Csr {
  std::vector<std::int64_t> group, row;
  std::vector<std::int32_t> col;
  std::vector<double> val;
};

Csr make(int band) {
  const std::int64_t n = 1000000, m = 9, succ = 4;
  std::mt19937_64 rng(static_cast<unsigned>(band + 1));
  std::uniform_int_distribution<std::int64_t> any(0, n - 1), near(-band, band);
  std::uniform_real_distribution<double> w(0.1, 1);
  Csr k;
  k.group.push_back(0);
  k.row.push_back(0);
  for (std::int64_t s = 0; s < n; ++s) {
    for (std::int64_t a = 0; a < m; ++a) {
      std::vector<std::pair<std::int64_t, double>> e;
      double total = 0;
      while (static_cast<std::int64_t>(e.size()) < succ) {
        const std::int64_t y =
            band == 0 ? any(rng) : std::clamp<std::int64_t>(s + near(rng), 0, n - 1);
        bool seen = false;
        for (auto& p : e)
          seen = seen || p.first == y;
        if (seen) continue;
        e.emplace_back(y, w(rng));
        total += e.back().second;
      }
      std::sort(e.begin(), e.end());
      for (auto& [y, p] : e) {
        k.col.push_back(static_cast<std::int32_t>(y));
        k.val.push_back(p / total);
      }
      k.row.push_back(static_cast<std::int64_t>(k.col.size()));
    }
    k.group.push_back(static_cast<std::int64_t>(k.row.size()) - 1);
  }
  return k;
}

// Variant 0: none; 1, 2: the successors of the state 4 or 8 ahead; 3: 48 entries ahead.
template <int Variant>
void sweep(const Csr& k, const double* next, double* out, const double* target, const double* safe,
           int threads) {
  const auto n = static_cast<std::int64_t>(k.group.size()) - 1;
  const auto nnz = static_cast<std::int64_t>(k.col.size());
  const std::int64_t* g = k.group.data();
  const std::int64_t* r = k.row.data();
  const std::int32_t* c = k.col.data();
  const double* v = k.val.data();
  constexpr std::int64_t ahead = Variant == 1 ? 4 : 8;
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::int64_t s = 0; s < n; ++s) {
    if constexpr (Variant == 1 || Variant == 2) {
      if (s + ahead < n)
        for (std::int64_t e = r[g[s + ahead]]; e < r[g[s + ahead + 1]]; ++e)
          __builtin_prefetch(next + c[e]);
    }
    double best = -1;
    for (std::int64_t q = g[s]; q < g[s + 1]; ++q) {
      double h = 0;
      for (std::int64_t e = r[q]; e < r[q + 1]; ++e) {
        if constexpr (Variant == 3) {
          if (e + 48 < nnz) __builtin_prefetch(next + c[e + 48]);
        }
        h += v[e] * next[c[e]];
      }
      best = h > best ? h : best;
    }
    const double a = target[s], b = safe[s] - target[s];
    out[s] = a + (b > 0 ? b * best : 0.0);
  }
  (void)threads;
}

}  // namespace

int main() {
  const char* names[] = {"plain", "4 states ahead", "8 states ahead", "48 entries ahead"};
  for (int band : {0, 60}) {
    const Csr k = make(band);
    const std::int64_t n = 1000000;
    std::vector<double> target(n, 0), safe(n, 1), x(n), y(n);
    for (std::int64_t s = 0; s < n; ++s) {
      if (s % 97 == 0) target[static_cast<std::size_t>(s)] = 1;
      if (s % 13 == 5 && s % 97 != 0) safe[static_cast<std::size_t>(s)] = 0;
    }
    for (int threads : {1, 2}) {
      std::vector<double> t[4];
      auto run = [&](auto step, int i) {
        x = target;
        const auto t0 = std::chrono::steady_clock::now();
        for (int st = 0; st < 9; ++st) {
          step();
          std::swap(x, y);
        }
        t[i].push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
      };
      for (int rep = 0; rep < 7; ++rep) {
        run([&] { sweep<0>(k, x.data(), y.data(), target.data(), safe.data(), threads); }, 0);
        run([&] { sweep<1>(k, x.data(), y.data(), target.data(), safe.data(), threads); }, 1);
        run([&] { sweep<2>(k, x.data(), y.data(), target.data(), safe.data(), threads); }, 2);
        run([&] { sweep<3>(k, x.data(), y.data(), target.data(), safe.data(), threads); }, 3);
      }
      std::printf("%s, %d thread(s):", band == 0 ? "random" : "banded +-60", threads);
      for (int i = 0; i < 4; ++i) {
        std::sort(t[i].begin(), t[i].end());
        std::printf("  %s %.0f ms (%.2fx plain)", names[i], t[i][3], t[0][3] / t[i][3]);
      }
      std::printf("\n");
    }
  }
}
