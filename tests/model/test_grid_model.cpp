// SPDX-License-Identifier: Apache-2.0
// The grid abstraction: each row against hand-computed normal CDF differences and mass balance.
#include <catch2/catch.hpp>

// GCC 12 reports a false -Wmaybe-uninitialized in the destructor of the Noise variant (its
// UniformNoise alternative's Eigen storage) when a test builds several models in one scope.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <cmath>

#include "../support/gaussian_reference.h"
#include "reach/core/error.h"
#include "reach/core/normal.h"
#include "reach/model/grid_model.h"

using namespace reach;
using Catch::Matchers::Contains;

namespace {

// 1-D model x' = x + u + w on `cells` cells of [0, 1], one action u = shift.
GridModel line(Index cells, Boundary b, Noise noise, Real shift = 0, Real truncation = 0) {
  Grid grid({Axis::cells("x", 0, 1, cells)});
  auto dyn = std::make_shared<AffineDynamics>(Eigen::MatrixXd::Identity(1, 1),
                                              Eigen::MatrixXd::Constant(1, 1, 1.0),
                                              Eigen::VectorXd::Zero(1));
  Eigen::MatrixXd u(1, 1);
  u << shift;
  return GridModel{grid,
                   {b},
                   {ModeModel{"m", dyn, std::move(noise)}},
                   ActionSpace::from_list({"u"}, {"u"}, u),
                   {},
                   truncation};
}

Real entry(const TransitionKernel& k, Index row, Index col) {
  for (Index e = k.row_begin(row); e < k.row_end(row); ++e)
    if (k.columns()[static_cast<std::size_t>(e)] == col)
      return k.values()[static_cast<std::size_t>(e)];
  return 0;
}

GaussianNoise sigma(Real s) {
  return GaussianNoise{Eigen::VectorXd::Constant(1, s)};
}

}  // namespace

TEST_CASE("1-D Gaussian rows are differences of the normal CDF", "[model][grid]") {
  auto model = line(10, Boundary::Absorb, sigma(0.1));
  auto built = build_grid_kernel(model);
  const auto& k = *built.kernel;
  // From cell 3 (center 0.35) into cell 4 [0.4, 0.5): Phi(1.5) - Phi(0.5) (hand calculation).
  CHECK(entry(k, 3, 4) == Approx(normal_cdf(1.5) - normal_cdf(0.5)).epsilon(1e-12));
  CHECK(entry(k, 3, 3) == Approx(normal_cdf(0.5) - normal_cdf(-0.5)).epsilon(1e-12));
  // Absorbing: from cell 0 (center 0.05) the mass below 0 is lost: Phi(-0.5).
  CHECK(1 - k.row_sum(0) == Approx(normal_cdf(-0.5)).epsilon(1e-9));
  CHECK(built.report.max_row_absorbed == Approx(normal_cdf(-0.5)).epsilon(1e-9));
}

TEST_CASE("Saturating and periodic boundaries keep all mass", "[model][grid]") {
  SECTION("saturate: the mass beyond an edge lands in the edge cell") {
    auto k = *build_grid_kernel(line(10, Boundary::Saturate, sigma(0.1), 0.3)).kernel;
    for (Index r = 0; r < k.num_rows(); ++r)
      CHECK(k.row_sum(r) == Approx(1.0).epsilon(1e-12));
    // From cell 9 (0.95) shifted to 1.25: P(y >= 0.9) = Phi(3.5) in cell 9.
    CHECK(entry(k, 9, 9) == Approx(normal_cdf(3.5)).epsilon(1e-12));
  }
  SECTION("periodic: mass leaving at 1 comes back at 0") {
    auto k = *build_grid_kernel(line(10, Boundary::Periodic, sigma(0.1), 0.1)).kernel;
    for (Index r = 0; r < k.num_rows(); ++r)
      CHECK(k.row_sum(r) == Approx(1.0).epsilon(1e-12));
    // From cell 9 (0.95) shifted to 1.05 = 0.05 mod 1: cell 0 gets Phi(0.5) - Phi(-0.5).
    CHECK(entry(k, 9, 0) == Approx(normal_cdf(0.5) - normal_cdf(-0.5)).epsilon(1e-12));
  }
}

TEST_CASE("Uniform and discrete noise", "[model][grid]") {
  // Uniform on [-0.15, 0.15] from center 0.45: covers [0.3, 0.6): cells 3, 4, 5 get 1/3 each.
  auto u = *build_grid_kernel(line(10, Boundary::Absorb,
                                   UniformNoise{Eigen::VectorXd::Constant(1, -0.15),
                                                Eigen::VectorXd::Constant(1, 0.15)}))
                .kernel;
  CHECK(entry(u, 4, 3) == Approx(1.0 / 3));
  CHECK(entry(u, 4, 5) == Approx(1.0 / 3));
  // Discrete: +0.1 w.p. 0.25, -0.1 w.p. 0.75 from cell 0 (0.05): -0.05 leaves the grid.
  DiscreteNoise d{Eigen::Vector2d(0.1, -0.1), Eigen::Vector2d(0.25, 0.75)};
  auto k = *build_grid_kernel(line(10, Boundary::Absorb, d)).kernel;
  CHECK(entry(k, 0, 1) == Approx(0.25));
  CHECK(1 - k.row_sum(0) == Approx(0.75));
}

TEST_CASE("Truncated mass is reported, never renormalised", "[model][grid]") {
  auto model = line(50, Boundary::Saturate, sigma(0.05), 0.0, 1e-4);
  auto built = build_grid_kernel(model);
  const auto& k = *built.kernel;
  Real total_deficit = 0;
  for (Index r = 0; r < k.num_rows(); ++r) {
    CHECK(k.row_sum(r) <= 1.0);
    total_deficit += 1 - k.row_sum(r);
    for (Index e = k.row_begin(r); e < k.row_end(r); ++e)
      CHECK(k.values()[static_cast<std::size_t>(e)] >= 1e-4);
  }
  // Saturating rows lose mass only to the truncation: the deficits add up to what was dropped.
  CHECK(built.report.total_dropped == Approx(total_deficit).epsilon(1e-6));
  CHECK(built.report.max_row_dropped > 0);
  CHECK(built.report.max_row_dropped < 50 * 1e-4);
}

TEST_CASE("Rows of one cell per axis: kept, absorbed or truncated as by hand", "[model][grid]") {
  // Uniform noise on [-0.02, 0.02] from cell centers of width 0.1: one cell per row (the
  // builder's path for nearly deterministic dynamics). Hand values, from cell 9 (center 0.95):
  //   shift 0:    [0.93, 0.97] inside cell 9, p = 1;
  //   shift 0.06: [0.99, 1.03], a quarter in cell 9, three quarters absorbed;
  //   shift 0.08: [1.01, 1.05], all absorbed: an empty row.
  const UniformNoise noise{Eigen::VectorXd::Constant(1, -0.02), Eigen::VectorXd::Constant(1, 0.02)};
  for (double shift : {0.0, 0.06, 0.08}) {
    for (double truncation : {0.0, 0.3}) {
      INFO("shift " << shift << ", truncation " << truncation);
      const auto built = build_grid_kernel(line(10, Boundary::Absorb, noise, shift, truncation));
      const auto& k = *built.kernel;
      const Index r = k.find_row(9, 0);
      const Real kept = shift == 0.0 ? 1.0 : shift == 0.06 ? 0.25 : 0.0;
      const bool dropped = kept > 0 && kept < truncation;
      CHECK(k.row_end(r) - k.row_begin(r) == (kept > 0 && !dropped ? 1 : 0));
      CHECK(k.row_sum(r) == Approx(dropped ? 0.0 : kept).margin(1e-15));
      CHECK(built.report.max_row_dropped == Approx(dropped ? kept : 0.0).margin(1e-15));
      CHECK(built.report.max_row_absorbed == Approx(1 - kept).margin(1e-15));
      if (shift == 0.0)  // every other row stays in its cell with p = 1
        for (Index s = 0; s < 9; ++s)
          CHECK(entry(k, k.find_row(s, 0), s) == Approx(1.0).margin(1e-15));
    }
  }
}

TEST_CASE("Expression dynamics and a diagonal covariance match the affine diagonal kernel",
          "[model][grid]") {
  Grid grid({Axis::cells("a", 0, 1, 6), Axis::cells("b", -1, 1, 5)});
  Eigen::Matrix2d A;
  A << 0.9, 0.1, -0.2, 1.0;
  Eigen::MatrixXd B(2, 1);
  B << 0.1, 0.0;
  Eigen::Vector2d c(0.05, 0.0);
  auto actions = ActionSpace::grid({{"u", -1, 1, 3}});
  auto affine = std::make_shared<AffineDynamics>(A, B, c);
  auto expr = std::make_shared<ExpressionDynamics>(
      std::vector<std::string>{"0.9*a + 0.1*b + 0.1*u + 0.05", "-0.2*a + b"},
      std::vector<std::string>{"a", "b"}, std::vector<std::string>{"u"});
  GaussianNoise diag{Eigen::Vector2d(0.1, 0.2)};
  Eigen::Matrix2d cov = Eigen::Vector2d(0.01, 0.04).asDiagonal();
  std::vector<Boundary> b{Boundary::Absorb, Boundary::Saturate};
  auto k1 =
      *build_grid_kernel(GridModel{grid, b, {ModeModel{"m", affine, diag}}, actions, {}, 0}).kernel;
  auto k2 =
      *build_grid_kernel(GridModel{grid, b, {ModeModel{"m", expr, diag}}, actions, {}, 0}).kernel;
  auto k3 =
      *build_grid_kernel(GridModel{grid,
                                   b,
                                   {ModeModel{"m", affine, CorrelatedGaussianNoise::make(cov)}},
                                   actions,
                                   {},
                                   1e-300})
           .kernel;
  REQUIRE(k1.num_rows() == k2.num_rows());
  for (Index r = 0; r < k1.num_rows(); ++r)
    for (Index y = 0; y < grid.size(); ++y) {
      INFO("row " << r << " successor " << y);
      REQUIRE(entry(k2, r, y) == Approx(entry(k1, r, y)).margin(1e-14));
      REQUIRE(entry(k3, r, y) == Approx(entry(k1, r, y)).margin(1e-12));
    }
}

TEST_CASE("Hybrid models multiply mode switching with the spatial kernel", "[model][grid]") {
  Grid grid({Axis::cells("x", 0, 1, 4)});
  auto stay = std::make_shared<AffineDynamics>(
      Eigen::MatrixXd::Identity(1, 1), Eigen::MatrixXd::Zero(1, 1), Eigen::VectorXd::Zero(1));
  Noise none = GaussianNoise{Eigen::VectorXd::Zero(1)};
  auto p = std::make_shared<const Expression>("0.5*s + 0.1*x", std::vector<std::string>{"x", "s"});
  Eigen::MatrixXd inputs(2, 1);
  inputs << 0, 1;
  GridModel model{grid,
                  {Boundary::Absorb},
                  {ModeModel{"a", stay, none}, ModeModel{"b", stay, none}},
                  ActionSpace::from_list({"keep", "switch"}, {"s"}, inputs),
                  {ModeSwitch{0, 1, p}, ModeSwitch{1, 0, 0.25}},
                  0};
  auto k = *build_grid_kernel(model).kernel;
  // State (a, cell 2), center 0.625, action "switch": to b w.p. 0.5 + 0.0625, same cell.
  const Index row = k.find_row(2, 1);
  CHECK(entry(k, row, 4 + 2) == Approx(0.5625));
  CHECK(entry(k, row, 2) == Approx(0.4375));
  // Mode b switches back w.p. 0.25 whatever the action.
  CHECK(entry(k, k.find_row(4 + 1, 0), 1) == Approx(0.25));
  // An expression that leaves [0, 1] is an error naming the point.
  auto bad = std::make_shared<const Expression>("2*x", std::vector<std::string>{"x", "s"});
  model.switches = {ModeSwitch{0, 1, bad}};
  CHECK_THROWS_WITH(build_grid_kernel(model),
                    Contains("'a' -> 'b': probability 1.25 at (x = 0.625)"));
}

TEST_CASE("Correlated Gaussian rows against independent integrals, with the reported error",
          "[model][grid][noise]") {
  using namespace reach::test;
  SECTION("issue 8's case: next state = w, rho = 0.999, 10 x 100 cells on [-5, 5]^2") {
    Grid grid({Axis::cells("a", -5, 5, 10), Axis::cells("b", -5, 5, 100)});
    auto zero = std::make_shared<AffineDynamics>(
        Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(2, 1), Eigen::VectorXd::Zero(2));
    Eigen::Matrix2d cov;
    cov << 1, 0.999, 0.999, 1;
    const auto built = build_grid_kernel(
        GridModel{grid,
                  {Boundary::Absorb, Boundary::Absorb},
                  {ModeModel{"m", zero, CorrelatedGaussianNoise::make(cov)}},
                  ActionSpace::from_list({"u"}, {"u"}, Eigen::MatrixXd::Zero(1, 1)),
                  {},
                  0});
    const auto& k = *built.kernel;
    const Real error = built.report.max_row_integration_error;
    CHECK(error > 0);
    CHECK(error < 1e-9);
    // P(next in [-5, 5] x [1.0, 1.3]): cells b = 60, 61, 62 of every a-column. Reference: the
    // issue's 0.0618548 (7 digits) and the long-double integral.
    const Long reference = box_reference(cov, Eigen::Vector2d(-5, 1.0), Eigen::Vector2d(5, 1.3));
    for (Index row : {Index{0}, Index{517}, k.num_rows() - 1}) {
      Real sum = 0;
      for (Index a = 0; a < 10; ++a)
        for (Index b = 60; b <= 62; ++b)
          sum += entry(k, row, grid.flat(std::vector<Index>{a, b}));
      INFO("row " << row);
      CHECK(std::abs(sum - 0.0618548) < 5e-8);
      CHECK(std::abs(sum - reference) <= error);
    }
  }
  SECTION("affine dynamics, a general covariance, absorbing and saturating edges") {
    Grid grid({Axis::cells("a", 0, 1, 12), Axis::cells("b", -1, 1, 16)});
    Eigen::Matrix2d A;
    A << 0.9, 0.1, -0.2, 1.0;
    auto affine = std::make_shared<AffineDynamics>(A, Eigen::MatrixXd::Zero(2, 1),
                                                   Eigen::Vector2d(0.05, 0.0));
    for (Real rho : {-0.95, 0.3, 0.999}) {
      Eigen::Matrix2d cov;
      cov << 0.01, rho * 0.1 * 0.2, rho * 0.1 * 0.2, 0.04;
      const auto built = build_grid_kernel(
          GridModel{grid,
                    {Boundary::Absorb, Boundary::Saturate},
                    {ModeModel{"m", affine, CorrelatedGaussianNoise::make(cov)}},
                    ActionSpace::from_list({"u"}, {"u"}, Eigen::MatrixXd::Zero(1, 1)),
                    {},
                    0});
      const auto& k = *built.kernel;
      const Real error = built.report.max_row_integration_error;
      std::vector<Real> x(2), m(2);
      for (Index s = 0; s < grid.size(); s += 7) {
        grid.center(s, x);
        const Real u0 = 0;
        affine->apply(x.data(), &u0, m.data());
        Real row_error = 0;
        for (Index c = 0; c < grid.size(); ++c) {
          const auto ij = grid.multi_index(c);
          const Axis &ax = grid.axis(0), &bx = grid.axis(1);
          Eigen::Vector2d lo(ax.domain_lo() + static_cast<Real>(ij[0]) * ax.step() - m[0],
                             bx.domain_lo() + static_cast<Real>(ij[1]) * bx.step() - m[1]);
          Eigen::Vector2d hi = lo + Eigen::Vector2d(ax.step(), bx.step());
          if (ij[1] == 0) lo(1) = -INFINITY;  // saturating: the edge cells extend outwards
          if (ij[1] == bx.size() - 1) hi(1) = INFINITY;
          row_error += std::abs(entry(k, s, c) - static_cast<Real>(box_reference(cov, lo, hi)));
        }
        INFO("rho " << rho << " state " << s);
        CHECK(row_error <= error);
      }
    }
  }
  SECTION("rows whose means differ by whole cells are the same row, shifted") {
    Grid grid({Axis::cells("a", 0, 4, 40), Axis::cells("b", 0, 4, 40)});
    auto identity = std::make_shared<AffineDynamics>(
        Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Zero(2, 1), Eigen::VectorXd::Zero(2));
    Eigen::Matrix2d cov;
    cov << 0.01, 0.008, 0.008, 0.01;
    const auto k = *build_grid_kernel(
                        GridModel{grid,
                                  {Boundary::Absorb, Boundary::Absorb},
                                  {ModeModel{"m", identity, CorrelatedGaussianNoise::make(cov)}},
                                  ActionSpace::from_list({"u"}, {"u"}, Eigen::MatrixXd::Zero(1, 1)),
                                  {},
                                  1e-14})
                        .kernel;
    const Index s1 = grid.flat(std::vector<Index>{15, 20}),
                s2 = grid.flat(std::vector<Index>{22, 9});
    REQUIRE(k.row_end(s1) - k.row_begin(s1) == k.row_end(s2) - k.row_begin(s2));
    for (Index e = 0; e < k.row_end(s1) - k.row_begin(s1); ++e) {
      const auto e1 = static_cast<std::size_t>(k.row_begin(s1) + e);
      const auto e2 = static_cast<std::size_t>(k.row_begin(s2) + e);
      CHECK(k.columns()[e2] - k.columns()[e1] == s2 - s1);
      CHECK(k.values()[e2] == k.values()[e1]);
    }
  }
}

TEST_CASE("Correlated Gaussian rows in three dimensions against the one-factor integral",
          "[model][grid][noise]") {
  // Equicorrelated noise (rho = 0.6, sigma = 0.25) on 5^3 cells of [0, 1.25]^3, next = x + w,
  // absorbing: every entry of the rows of a corner cell, its diagonal neighbour and the centre
  // against the independent one-factor integral of tests/support/gaussian_reference.h; each
  // row's summed error within the reported bound. (5^3, not more: the build integrates every
  // cell pair at truncation 0, which took 40-85 s under the sanitizers at 6^3.)
  using namespace reach::test;
  Grid grid(
      {Axis::cells("a", 0, 1.25, 5), Axis::cells("b", 0, 1.25, 5), Axis::cells("c", 0, 1.25, 5)});
  auto identity = std::make_shared<AffineDynamics>(
      Eigen::MatrixXd::Identity(3, 3), Eigen::MatrixXd::Zero(3, 1), Eigen::VectorXd::Zero(3));
  const Real rho = 0.6, s = 0.25;
  Eigen::MatrixXd cov = Eigen::MatrixXd::Constant(3, 3, rho * s * s);
  cov.diagonal().setConstant(s * s);
  const auto built =
      build_grid_kernel(GridModel{grid,
                                  {Boundary::Absorb, Boundary::Absorb, Boundary::Absorb},
                                  {ModeModel{"m", identity, CorrelatedGaussianNoise::make(cov)}},
                                  ActionSpace::from_list({"u"}, {"u"}, Eigen::MatrixXd::Zero(1, 1)),
                                  {},
                                  0});
  const auto& k = *built.kernel;
  const Real error = built.report.max_row_integration_error;
  CHECK(error < 1e-8);
  std::vector<Real> x(3);
  for (Index state : {Index{0}, Index{31}, Index{62}}) {  // cells (0,0,0), (1,1,1), (2,2,2)
    grid.center(state, x);
    Real row_error = 0;
    for (Index c = 0; c < grid.size(); ++c) {
      const auto ijk = grid.multi_index(c);
      Eigen::VectorXd lo(3), hi(3);
      for (Index j = 0; j < 3; ++j) {
        lo(j) = (static_cast<Real>(ijk[static_cast<std::size_t>(j)]) * 0.25 -
                 x[static_cast<std::size_t>(j)]) /
                s;
        hi(j) = lo(j) + 1.0;
      }
      row_error +=
          std::abs(entry(k, state, c) - static_cast<Real>(equicorrelated_reference(rho, lo, hi)));
    }
    INFO("state " << state << " row error " << row_error << " reported " << error);
    CHECK(row_error <= error + 1e-14);
  }
}
