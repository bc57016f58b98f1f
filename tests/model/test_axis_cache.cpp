// SPDX-License-Identifier: Apache-2.0
// The per-axis distribution cache of the sparse builder (src/model/axis_distribution.h): it must
// return exactly axis_distribution's lists, keep them valid, and give up on axes whose means do
// not repeat.
#include <catch2/catch.hpp>

#include <random>

#include "../../libreach/src/model/axis_distribution.h"

using namespace reach;
using namespace reach::detail;

TEST_CASE("The axis cache returns axis_distribution's lists, repeated means or not",
          "[model][kernel]") {
  const Axis ax = Axis::cells("x", 0.0, 1.0, 40);
  const Noise noise = GaussianNoise{Eigen::Vector2d(0.03, 0.01)};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.1, 1.1);
  // Axis 0 sees 50 means again and again (hits); axis 1 a new mean every time, so the cache
  // turns off after its trial lookups, and the lists must still be right.
  std::vector<double> repeating(50);
  for (double& m : repeating)
    m = u(rng);
  AxisDistributionCache cache;
  std::vector<Entry> scratch0, scratch1, expected;
  std::vector<std::pair<const std::vector<Entry>*, double>> kept;  // references from hits
  for (int row = 0; row < 10000; ++row) {
    for (Boundary b : {Boundary::Absorb, Boundary::Saturate, Boundary::Periodic}) {
      const double m0 = repeating[static_cast<std::size_t>(row) % repeating.size()];
      const double m1 = u(rng);
      const auto& got0 = cache.get(ax, b, noise, 0, m0, scratch0);
      axis_distribution(ax, b, noise, 0, m0, expected);
      REQUIRE(got0 == expected);
      const auto& got1 = cache.get(ax, b, noise, 1, m1, scratch1);
      axis_distribution(ax, b, noise, 1, m1, expected);
      REQUIRE(got1 == expected);
      if (row < 3 && b == Boundary::Absorb && &got0 != &scratch0) kept.emplace_back(&got0, m0);
    }
  }
  // Lists handed out early are still the right ones after thousands of inserts.
  REQUIRE_FALSE(kept.empty());
  for (const auto& [list, m] : kept) {
    axis_distribution(ax, Boundary::Absorb, noise, 0, m, expected);
    CHECK(*list == expected);
  }
}
