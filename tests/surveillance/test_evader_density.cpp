// SPDX-License-Identifier: Apache-2.0
// Evader marginals by density propagation (evader_density.h): the mechanics against hand
// calculations and closed forms, the histograms against sampling, and the spec's fields of both
// methods.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "../support/load.h"
#include "reach/core/normal.h"
#include "reach/surveillance/evader_density.h"
#include "reach/surveillance/plugin.h"

namespace fs = std::filesystem;
using namespace reach;
using namespace reach::surveillance;

namespace {

double total_mass(const Marginal& m) {
  double t = m.outside;
  for (double p : m.probability)
    t += p;
  return t;
}

// Probability-weighted mean of the cells' positions (mass outside the arena excluded).
Eigen::Vector2d cell_mean(const Marginal& m) {
  Eigen::Vector2d s = Eigen::Vector2d::Zero();
  double t = 0;
  for (std::size_t i = 0; i < m.cells.size(); ++i) {
    s += m.probability[i] * m.center[i];
    t += m.probability[i];
  }
  return s / t;
}

}  // namespace

TEST_CASE("The turn's bin distribution by hand", "[surveillance][density]") {
  UnicycleModel m;
  const double bin = 2 * M_PI / 256;
  const auto p = heading_step_distribution(m, bin);
  // Bins t = -T..T reach the bound pi dt = 0.785 rad: T = ceil(0.785 / bin - 1/2) = 32.
  REQUIRE(p.size() == 65);
  double total = 0, var = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double t = static_cast<double>(i) - 32;
    total += p[i];
    var += p[i] * t * t * bin * bin;
    CHECK(p[i] == Approx(p[p.size() - 1 - i]).epsilon(1e-12));  // symmetric
  }
  CHECK(total == Approx(1.0).epsilon(1e-14));
  // Binning a normal of variance s^2 = nu dt^2 adds bin^2 / 12 (Sheppard); the truncation at
  // 5 s removes about 1.5e-5 s^2 (the truncated normal's variance factor 1 - 2 z phi(z) / (1 -
  // 2 Phi(-z)), z = 5).
  const double s2 = m.turn_rate_variance * m.dt * m.dt;
  CHECK(var == Approx(s2 + bin * bin / 12).epsilon(1e-4));
  // No turn-rate noise: one tap.
  m.turn_rate_variance = 0;
  CHECK(heading_step_distribution(m, bin) == std::vector<double>{1.0});
}

TEST_CASE("Without turn-rate noise the density is a point on the straight line",
          "[surveillance][density]") {
  UnicycleModel m;
  m.turn_rate_variance = 0;
  const EvaderState start{1.0, 1.5, 0.3};
  for (auto position : {CellPosition::Center, CellPosition::SampleMean}) {
    const auto marg = evader_density_marginals(m, start, 6, GroundGrid{}, {}, position);
    for (std::size_t k = 0; k < marg.size(); ++k) {
      // x_k = x_0 + k v dt (sin phi, cos phi): one cell, pinned to the exact position.
      const double d = static_cast<double>(k) * m.speed * m.dt;
      REQUIRE(marg[k].cells.size() == 1);
      CHECK(marg[k].probability[0] == 1.0);
      CHECK(marg[k].center[0].x() == Approx(start.x + d * std::sin(start.phi)).epsilon(1e-14));
      CHECK(marg[k].center[0].y() == Approx(start.y + d * std::cos(start.phi)).epsilon(1e-14));
    }
  }
}

TEST_CASE("Density marginals conserve mass and follow the closed-form mean path",
          "[surveillance][density]") {
  UnicycleModel m;
  const EvaderState start{1.9, 2.0, 0.46};
  const Index N = 9;
  DensityReport report;
  const DensityOptions options;
  const auto marg = evader_density_marginals(m, start, N, GroundGrid{}, options,
                                             CellPosition::Center, {}, &report);
  REQUIRE(marg.size() == 10);
  CHECK(report.dropped_mass < 1e-9);
  CHECK(report.dropped_mass > 0);  // the far tails are dropped, and counted
  // The propagation moves every point mass by its bin's heading and merges by sums, so the mean
  // position is that of the discrete heading walk exactly: E[sin phi_j] = Im(e^{i phi_0} c^j) with
  // c = sum_t p_t cos(t bin) (the distribution is symmetric). The continuous model's mean has
  // c = E[cos(Omega dt)] ~ exp(-nu dt^2 / 2) (test_evader.cpp); binning moves c by about
  // bin^2 / 24 = 2.5e-5, so the two means agree to about v dt sum_j j 2.5e-5 = 7e-5 m.
  const double bin = 2 * M_PI / static_cast<double>(options.heading_bins);
  const auto p = heading_step_distribution(m, bin);
  double c = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    c += p[i] * std::cos((static_cast<double>(i) - static_cast<double>(p.size() / 2)) * bin);
  const double decay = std::exp(-m.turn_rate_variance * m.dt * m.dt / 2);
  Eigen::Vector2d discrete(start.x, start.y), continuous = discrete;
  for (Index k = 0; k <= N; ++k) {
    const auto& mk = marg[static_cast<std::size_t>(k)];
    INFO("k = " << k);
    CHECK(total_mass(mk) == Approx(1.0).margin(1e-9));
    CHECK(mk.outside == 0);  // the evader stays well inside the arena
    // Up to the dropped tails: about 1e-11 of mass, less than a metre from the mean.
    CHECK((mk.mean - discrete).norm() < 1e-10);
    CHECK((mk.mean - continuous).norm() < 1e-4);
    const double w = m.speed * m.dt;
    discrete += w * std::pow(c, static_cast<double>(k)) *
                Eigen::Vector2d(std::sin(start.phi), std::cos(start.phi));
    continuous += w * std::pow(decay, static_cast<double>(k)) *
                  Eigen::Vector2d(std::sin(start.phi), std::cos(start.phi));
  }
  // Cell positions at their masses' means reproduce the mean too; cell centres only to half a
  // cell.
  const auto means =
      evader_density_marginals(m, start, N, GroundGrid{}, options, CellPosition::SampleMean);
  for (std::size_t k = 0; k < means.size(); ++k) {
    CHECK((cell_mean(means[k]) - marg[k].mean).norm() < 1e-12);
    CHECK((cell_mean(marg[k]) - marg[k].mean).norm() < 0.0075 * std::sqrt(2.0));
  }
}

TEST_CASE("Density histograms agree with sampled ones", "[surveillance][density]") {
  UnicycleModel m;
  const EvaderState start{1.9, 2.0, 0.46};
  const Index N = 9, M = 200000;
  GroundGrid g;
  const auto dens = evader_density_marginals(m, start, N, g);
  const auto samp = evader_marginals(m, start, N, g, M, 23);
  // Mass in blocks of 4 x 4 cells (6 cm, one step's length): the sampled block mass has standard
  // error sqrt(p (1 - p) / M) <= 0.0011. The density's own error, measured against 1.6·10^7
  // trajectories (docs/surveillance.md), is at most about 0.016 per covering value at 256 bins;
  // a block is such a value. A wrong step (sin and cos swapped, the new heading used for the
  // move) moves whole blocks of mass and fails by far more.
  const Index block = 4, bx = (g.nx() + block - 1) / block, by = (g.ny() + block - 1) / block;
  for (Index k : {2, 3, 5, 9}) {
    std::vector<double> a(static_cast<std::size_t>(bx * by)), b(a.size());
    auto add = [&](const Marginal& mk, std::vector<double>& to) {
      for (std::size_t i = 0; i < mk.cells.size(); ++i) {
        const Index ci = mk.cells[i] % g.nx() / block, cj = mk.cells[i] / g.nx() / block;
        to[static_cast<std::size_t>(cj * bx + ci)] += mk.probability[i];
      }
    };
    add(dens[static_cast<std::size_t>(k)], a);
    add(samp[static_cast<std::size_t>(k)], b);
    double worst = 0, tv = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const double se = std::sqrt(b[i] * (1 - b[i]) / static_cast<double>(M));
      worst = std::max(worst, std::abs(a[i] - b[i]) - 4 * se);
      tv += 0.5 * std::abs(a[i] - b[i]);
    }
    INFO("k = " << k << ": total variation over blocks " << tv);
    CHECK(worst <= 0.016);
    CHECK(tv <= 0.06);
  }
}

TEST_CASE("An uncertain start is discretised exactly at k = 0", "[surveillance][density]") {
  UnicycleModel m;
  const EvaderState start{1.9, 2.0, 0.46};
  GroundGrid g;
  const StartUncertainty sd{0.02, 0.1};
  const auto marg = evader_density_marginals(m, start, 3, g, {}, CellPosition::Center, sd);
  // The cell [x_a, x_a + cell) x [y_a, y_a + cell) holds Phi-differences of the two coordinates:
  // the cell containing the start, by hand from normal_interval.
  const Index c = g.cell_of(start.x, start.y);
  const Eigen::Vector2d lo = g.center(c) - Eigen::Vector2d::Constant(g.cell / 2);
  const double px = normal_interval((lo.x() - start.x) / sd.position_sd,
                                    (lo.x() + g.cell - start.x) / sd.position_sd);
  const double py = normal_interval((lo.y() - start.y) / sd.position_sd,
                                    (lo.y() + g.cell - start.y) / sd.position_sd);
  const auto& m0 = marg[0];
  const auto it = std::find(m0.cells.begin(), m0.cells.end(), c);
  REQUIRE(it != m0.cells.end());
  CHECK(m0.probability[static_cast<std::size_t>(it - m0.cells.begin())] ==
        Approx(px * py).epsilon(1e-12));
  CHECK((m0.mean - Eigen::Vector2d(start.x, start.y)).norm() < 1e-12);
  for (const auto& mk : marg)
    CHECK(total_mass(mk) == Approx(1.0).margin(1e-12));
}

TEST_CASE("Spec: the density method and its fields", "[surveillance][density][errors]") {
  std::ifstream in(fs::path(REACH_SOURCE_DIR) / "examples" / "surveillance" / "track_1.json");
  const auto base = nlohmann::json::parse(in);
  BuildOptions no_kernel;
  no_kernel.build_kernel = false;
  {
    auto j = base;
    j["surveillance"]["marginals"] = {{"method", "density"}, {"heading_bins", 64}};
    auto a = test::load_json(j, "track_1", no_kernel);
    const auto s = a.built.sections.at("surveillance")->summary();
    CHECK(s.at("marginal_method") == "density");
    CHECK(s.at("heading_bins") == 64);
    CHECK(s.at("dropped_mass").get<double>() < 1e-9);
    CHECK(a.built.covering_standard_error == 0);  // nothing is sampled
  }
  {
    auto j = base;
    j["surveillance"]["marginals"] = {{"method", "density"}, {"samples", 1000}};
    CHECK_THROWS_WITH(test::load_json(j, "track_1", no_kernel),
                      Catch::Matchers::Contains("at /surveillance/marginals/samples: \"samples\" "
                                                "applies to \"method\": \"sampling\""));
  }
  {
    auto j = base;
    j["surveillance"]["marginals"] = {{"samples", 2000}, {"sequence", "sobol"}};
    auto a = test::load_json(j, "track_1", no_kernel);
    const auto s = a.built.sections.at("surveillance")->summary();
    CHECK(s.at("marginal_method") == "sampling");
    CHECK(s.at("marginal_sequence") == "sobol");
    j["surveillance"]["marginals"] = {{"method", "density"}, {"sequence", "sobol"}};
    CHECK_THROWS_WITH(test::load_json(j, "track_1", no_kernel),
                      Catch::Matchers::Contains("at /surveillance/marginals/sequence: \"sequence\" "
                                                "applies to \"method\": \"sampling\""));
  }
  {
    auto j = base;
    j["surveillance"]["marginals"]["heading_bins"] = 64;
    CHECK_THROWS_WITH(test::load_json(j, "track_1", no_kernel),
                      Catch::Matchers::Contains("at /surveillance/marginals/heading_bins: "
                                                "\"heading_bins\" applies to \"method\": "
                                                "\"density\""));
  }
}

TEST_CASE("The density refuses, before allocating, what exceeds its memory limit",
          "[surveillance][density][errors]") {
  // Fuzzer finding: a spec with many heading bins and subcells took 2.4 GB and more than 28 s
  // under a build limit of 8 MB. With 2^16 bins and 16^2 subcells, one step of the turn alone
  // asks for 2^16 x 256 x 72 bytes = 1.2 GB, far above 1 MiB.
  UnicycleModel m;
  DensityOptions options;
  options.heading_bins = 1 << 16;
  options.subcells = 16;
  options.memory_limit_bytes = 1 << 20;
  CHECK_THROWS_WITH(
      evader_density_marginals(m, EvaderState{1.9, 2.0, 0.46}, 10, GroundGrid{}, options),
      Catch::Matchers::Contains("more than the memory limit allows"));
  // The default limit leaves the ordinary case alone.
  options = {};
  CHECK(evader_density_marginals(m, EvaderState{1.9, 2.0, 0.46}, 3, GroundGrid{}, options).size() ==
        4);
  // Through the spec, the build's memory limit is the density's.
  std::ifstream in(fs::path(REACH_SOURCE_DIR) / "examples" / "surveillance" / "track_1.json");
  auto j = nlohmann::json::parse(in);
  j["surveillance"]["marginals"] = {
      {"method", "density"}, {"heading_bins", 1 << 16}, {"subcells", 16}};
  BuildOptions limited;
  limited.build_kernel = false;
  limited.memory_limit_bytes = 8.0 * 1024 * 1024;
  CHECK_THROWS_WITH(test::load_json(j, "track_1", limited),
                    Catch::Matchers::Contains("more than the memory limit allows"));
}
