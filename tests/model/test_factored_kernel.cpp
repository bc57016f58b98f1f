// SPDX-License-Identifier: Apache-2.0
// The factored kernel against the explicit matrix that build_grid_kernel builds for the same
// model with truncation 0 (the independent reference: products of the per-axis factors stored
// entry by entry, summed row by row). Both must agree to 1e-12 for every state and action, and
// so must every value function solved or evaluated on them.
#include <catch2/catch.hpp>

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <cmath>
#include <random>

#include "reach/core/error.h"
#include "reach/model/factored_kernel.h"
#include "reach/model/row_copies.h"
#include "reach/problem/reach_avoid_problem.h"
#include "reach/solve/backward_recursion.h"
#include "reach/solve/unbounded.h"

using namespace reach;
using Catch::Matchers::Contains;

namespace {

std::shared_ptr<const Dynamics> expressions(std::vector<std::string> f,
                                            std::vector<std::string> state,
                                            std::vector<std::string> inputs) {
  return std::make_shared<ExpressionDynamics>(std::move(f), std::move(state), std::move(inputs));
}

ActionSpace three_inputs() {
  Eigen::MatrixXd u(3, 1);
  u << -0.4, 0.0, 0.7;
  return ActionSpace::from_list({"left", "stay", "right"}, {"u"}, u);
}

// Bilinear 3-D dynamics, each axis coupled to another (and one to all three), with every
// boundary kind.
GridModel coupled_3d() {
  Grid grid({Axis::cells("a", 0, 3, 6), Axis::cells("b", -1, 1, 5), Axis::cells("c", 0, 2, 4)});
  auto f = expressions({"a + 0.3 * b * u + 0.1", "0.8 * b + 0.2 * c * u", "c + 0.1 * a * b - u"},
                       {"a", "b", "c"}, {"u"});
  GaussianNoise noise{Eigen::Vector3d(0.35, 0.25, 0.4)};
  return GridModel{grid,
                   {Boundary::Absorb, Boundary::Saturate, Boundary::Periodic},
                   {ModeModel{"m", f, noise}},
                   three_inputs(),
                   {},
                   0.0};
}

// Each axis on its own (diagonal A), uniform noise, and a second axis the dynamics set from the
// input alone (f_1 = u: no source axis at all).
GridModel separable_2d() {
  Grid grid({Axis::cells("x", 0, 1, 7), Axis::cells("y", 0, 1, 6)});
  auto f = expressions({"0.9 * x + 0.1 * u", "0.5 + 0.3 * u"}, {"x", "y"}, {"u"});
  UniformNoise noise{Eigen::Vector2d(-0.15, -0.1), Eigen::Vector2d(0.2, 0.1)};
  return GridModel{
      grid, {Boundary::Absorb, Boundary::Absorb}, {ModeModel{"m", f, noise}}, three_inputs(), {},
      0.0};
}

// Two modes with different dynamics and noise, switching by a constant and by an expression.
GridModel hybrid_2d() {
  Grid grid({Axis::cells("x", 0, 2, 6), Axis::cells("y", 0, 1, 4)});
  auto slow = std::make_shared<AffineDynamics>(Eigen::Matrix2d::Identity(),
                                               Eigen::Vector2d(0.3, 0.0), Eigen::Vector2d::Zero());
  auto fast = expressions({"x + u * (1 + y)", "y * 0.9"}, {"x", "y"}, {"u"});
  GridModel m{grid,
              {Boundary::Saturate, Boundary::Absorb},
              {ModeModel{"slow", slow, GaussianNoise{Eigen::Vector2d(0.2, 0.15)}},
               ModeModel{"fast", fast, GaussianNoise{Eigen::Vector2d(0.4, 0.1)}}},
              three_inputs(),
              {},
              0.0};
  std::vector<std::string> vars{"x", "y", "u"};
  m.switches.push_back(ModeSwitch{0, 1, Real{0.25}});
  m.switches.push_back(ModeSwitch{
      1, 0, std::make_shared<const Expression>("0.1 + 0.2 * x / 2 + 0.1 * abs(u)", vars)});
  return m;
}

std::vector<Real> random_values(Index n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<Real> u(0, 1);
  std::vector<Real> v(static_cast<std::size_t>(n));
  for (auto& x : v)
    x = u(rng);
  return v;
}

// max over states and actions of |factored H - sparse H| for a random V.
Real largest_difference(const GridModel& model) {
  const FactoredKernel factored(model);
  const auto sparse = build_grid_kernel(model).kernel;
  const Index n = model.num_states();
  const auto v = random_values(n, 7);
  std::vector<Real> h(static_cast<std::size_t>(n));
  auto work = factored.make_workspace();
  Real worst = 0;
  for (ActionId a = 0; a < static_cast<ActionId>(model.actions.size()); ++a) {
    factored.expectation(a, v.data(), h.data(), work.get(), 1);
    for (Index s = 0; s < n; ++s) {
      const Index r = sparse->find_row(s, a);
      REQUIRE(r >= 0);
      worst = std::max(worst,
                       std::abs(h[static_cast<std::size_t>(s)] - sparse->expectation(r, v.data())));
    }
  }
  return worst;
}

ReachAvoidProblem problem_on(std::shared_ptr<const KernelOperator> kernel, const GridModel& model,
                             Index N) {
  const Index n = model.num_states();
  std::vector<Real> target(static_cast<std::size_t>(n)), safe(static_cast<std::size_t>(n));
  for (Index s = 0; s < n; ++s) {
    const auto x = model.grid.center(model.cell_of_state(s));
    target[static_cast<std::size_t>(s)] = x[0] > 0.75 * model.grid.axis(0).domain_hi() ? 1 : 0;
    safe[static_cast<std::size_t>(s)] = s % 11 == 3 ? 0.4 : 1;  // a random set's coverage
    if (target[static_cast<std::size_t>(s)] == 1) safe[static_cast<std::size_t>(s)] = 1;
  }
  return ReachAvoidProblem(
      std::move(kernel), CoveringSequence::constant(CoveringFunction::dense(std::move(target))),
      CoveringSequence::constant(CoveringFunction::dense(std::move(safe))), N, Direction::Sup);
}

}  // namespace

TEST_CASE("factored expectations equal the explicit matrix's rows", "[model][factored]") {
  SECTION("coupled bilinear 3-D, absorb/saturate/periodic") {
    CHECK(largest_difference(coupled_3d()) < 1e-12);
  }
  SECTION("separable 2-D, uniform noise, an axis set by the input alone") {
    CHECK(largest_difference(separable_2d()) < 1e-12);
  }
  SECTION("two modes with constant and state-dependent switching") {
    CHECK(largest_difference(hybrid_2d()) < 1e-12);
  }
}

TEST_CASE("a factored kernel records the mass its rows lose, as the matrix does",
          "[model][factored]") {
  // The matrix's validation sums each row's entries; the factored kernel multiplies the
  // per-axis factor sums. Absorbing boundaries make both lose mass.
  for (const GridModel& model : {coupled_3d(), separable_2d(), hybrid_2d()}) {
    const FactoredKernel factored(model);
    const auto sparse = build_grid_kernel(model).kernel;
    REQUIRE(sparse->deficit().max_row_deficit > 1e-3);
    CHECK(std::abs(factored.deficit().max_row_deficit - sparse->deficit().max_row_deficit) < 1e-12);
    const Index worst = factored.deficit().worst_row;
    CHECK(std::abs(1 - sparse->row_sum(worst) - sparse->deficit().max_row_deficit) < 1e-12);
    CHECK(std::abs(factored.deficit().rows_with_deficit - sparse->deficit().rows_with_deficit) <=
          2);
  }
}

TEST_CASE("backward recursion on a factored kernel equals the sparse solve", "[solve][factored]") {
  for (const GridModel& model : {coupled_3d(), hybrid_2d()}) {
    auto factored = std::make_shared<const FactoredKernel>(model);
    auto sparse = build_grid_kernel(model).kernel;
    const auto pf = problem_on(factored, model, 6);
    const auto ps = problem_on(sparse, model, 6);
    SolverSettings settings;
    settings.stored_values = StoredValues::AllStages;
    settings.threads = 1;
    const SolveResult rf = solve(pf, settings), rs = solve(ps, settings);
    CHECK(std::abs(rf.diagnostics.kernel_deficit.max_row_deficit -
                   rs.diagnostics.kernel_deficit.max_row_deficit) < 1e-12);
    for (Index k = 0; k <= 6; ++k)
      for (Index s = 0; s < model.num_states(); ++s)
        REQUIRE(std::abs(rf.value.stage(k)[static_cast<std::size_t>(s)] -
                         rs.value.stage(k)[static_cast<std::size_t>(s)]) < 1e-12);
    // The factored policy is optimal on the explicit matrix too (ties may break apart by
    // rounding, so the policies are compared through their values).
    const ValueFunction on_sparse = evaluate_policy(ps, rf.policy);
    const ValueFunction on_factored = evaluate_policy(pf, rf.policy);
    for (Index s = 0; s < model.num_states(); ++s) {
      CHECK(std::abs(on_sparse.stage(0)[static_cast<std::size_t>(s)] -
                     rs.value.stage(0)[static_cast<std::size_t>(s)]) < 1e-12);
      CHECK(std::abs(on_factored.stage(0)[static_cast<std::size_t>(s)] -
                     rs.value.stage(0)[static_cast<std::size_t>(s)]) < 1e-12);
    }
    // Any thread count gives the same bits.
    settings.threads = 2;
    const SolveResult r2 = solve(pf, settings);
    CHECK(r2.value.stage(0).size() == rf.value.stage(0).size());
    bool identical = true;
    for (Index s = 0; s < model.num_states(); ++s)
      identical = identical &&
                  r2.value.stage(0)[static_cast<std::size_t>(s)] ==
                      rf.value.stage(0)[static_cast<std::size_t>(s)] &&
                  r2.policy(0, s) == rf.policy(0, s);
    CHECK(identical);
  }
}

TEST_CASE("a factored problem builds its matrix only when asked", "[model][factored]") {
  const GridModel model = separable_2d();
  auto factored = std::make_shared<const FactoredKernel>(model);
  const auto p = problem_on(factored, model, 3);
  // Nothing is multiplied out silently: no explicit rows, and solvers that need them refuse.
  CHECK(p.explicit_kernel() == nullptr);
  CHECK(p.kernel().storage() == "factored");
  // (The unbounded solvers multiply it out themselves, after their own memory check: below.)
  CHECK(PolicyIteration().explain_unsupported(p.as_unbounded()).empty());
  const auto sparse = build_grid_kernel(model).kernel;
  // materialize() builds the same matrix (the model's truncation, here 0) on request ...
  const auto built = p.kernel().materialize();
  CHECK(built->num_nonzeros() == sparse->num_nonzeros());
  // ... after a memory check that names the estimate.
  CHECK_THROWS_WITH(p.kernel().materialize(1000.0),
                    Contains("explicit matrix of about") && Contains("GiB"));
}

TEST_CASE("a factored kernel's rows are the explicit matrix's rows", "[model][factored]") {
  // row(r) multiplies one row's per-axis factors out (simulation and export read rows so):
  // against build_grid_kernel, an independent product of the same factors, entry by entry.
  for (const GridModel& model : {separable_2d(), coupled_3d(), hybrid_2d()}) {
    const FactoredKernel factored(model);
    const auto sparse = build_grid_kernel(model).kernel;
    RowBuffer buffer;
    const RowGroups groups = factored.row_groups();
    REQUIRE(groups.num_rows() == sparse->num_rows());
    for (Index r = 0; r < groups.num_rows(); ++r) {
      const RowView row = factored.row(r, buffer);
      REQUIRE(row.values.size() ==
              static_cast<std::size_t>(sparse->row_end(r) - sparse->row_begin(r)));
      for (std::size_t e = 0; e < row.values.size(); ++e) {
        const auto se = static_cast<std::size_t>(sparse->row_begin(r)) + e;
        CHECK(row.columns[e] == sparse->columns()[se]);
        CHECK(row.values[e] == Approx(sparse->values()[se]).epsilon(1e-14));
      }
    }
  }
}

TEST_CASE("models a factored kernel cannot take are refused with the reason", "[model][factored]") {
  GridModel model = separable_2d();
  Eigen::Matrix2d cov;
  cov << 0.04, 0.01, 0.01, 0.03;
  model.modes[0].noise = CorrelatedGaussianNoise::make(cov);
  CHECK_THAT(FactoredKernel::explain_unsupported(model), Contains("not independent across axes"));
  CHECK_THROWS_AS(FactoredKernel(model), ModelError);
}

TEST_CASE("the factored estimate counts the work the kernel does", "[model][factored]") {
  // The estimate bounds each band by the noise's support; the built kernel measures its bands.
  for (const GridModel& model : {coupled_3d(), separable_2d(), hybrid_2d()}) {
    const FactoredEstimate e = FactoredKernel::estimate(model);
    const FactoredKernel k(model);
    CHECK(k.multiply_adds_per_sweep() <= e.multiply_adds);
    CHECK(k.multiply_adds_per_sweep() > 0.2 * e.multiply_adds);
    CHECK(k.table_bytes() <= e.table_bytes);
  }
}

TEST_CASE("a non-finite mean is reported at its first point and action", "[model][factored]") {
  // log(a - 1.3) is NaN for a < 1.3 (the first cells): the tables are built per action in
  // parallel, and the error must be the one of the first action in order, at the first cell.
  GridModel model = coupled_3d();
  model.modes[0].dynamics =
      expressions({"a + 0 * log(a - 1.3) + 0.3 * b * u", "0.8 * b + 0.2 * c * u", "c - u"},
                  {"a", "b", "c"}, {"u"});
  CHECK_THROWS_WITH(FactoredKernel(model), Contains("non-finite a' at (a = 0.25, b = -0.8)") &&
                                               Contains("under action 'left'"));
}

// Issue 30, item 11: the unbounded solvers refused a factored kernel (and the CLI's unbounded
// path multiplied one out unchecked, into bad_alloc). They now multiply it out after a memory
// check; with truncation 0 that is the sparse builder's matrix, so the values are the sparse
// solve's to rounding (the reference: the same problem on build_grid_kernel's matrix).
TEST_CASE("an unbounded problem on a factored kernel is solved on its rows multiplied out",
          "[solve][factored][unbounded][regression]") {
  for (const GridModel& model : {separable_2d(), hybrid_2d()}) {
    const auto factored = problem_on(std::make_shared<const FactoredKernel>(model), model, 1);
    const auto sparse = problem_on(build_grid_kernel(model).kernel, model, 1);
    SolverSettings s;
    s.precision = 1e-12;
    auto compare = [&](const Solver& solver) {
      const auto a = solver.solve(factored.as_unbounded(), s, {});
      const auto b = solver.solve(sparse.as_unbounded(), s, {});
      for (Index x = 0; x < model.num_states(); ++x)
        CHECK(a.value.stage(0)[static_cast<std::size_t>(x)] ==
              Approx(b.value.stage(0)[static_cast<std::size_t>(x)]).margin(1e-10));
    };
    compare(PolicyIteration());
    compare(IntervalIteration());
  }
}

// The rows export copies out are counted from the factor lengths (every row here: at most 2^16),
// which must be the entries row() gives (none of these models' factors underflow to 0).
TEST_CASE("a factored kernel counts the entries its rows multiply out to",
          "[model][factored][memory][regression]") {
  for (const GridModel& model : {separable_2d(), coupled_3d(), hybrid_2d()}) {
    const FactoredKernel factored(model);
    RowBuffer buffer;
    double entries = 0;
    for (Index r = 0; r < factored.row_groups().num_rows(); ++r)
      entries += static_cast<double>(factored.row(r, buffer).values.size());
    CHECK(factored.computed_row_nonzeros() == entries);
    CHECK(computed_rows_bytes(factored) ==
          12 * entries + 12 * static_cast<double>(factored.row_groups().num_rows()));
  }
  CHECK_THROWS_WITH(refuse_above_memory_limit(2e9, "an export", 1e9),
                    Contains("an export needs about 1.86 GiB, more than the 0.931 GiB available "
                             "(limited by the memory limit asked for)"));
}
