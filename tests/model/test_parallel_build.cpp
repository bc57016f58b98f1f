// SPDX-License-Identifier: Apache-2.0
// Parallel kernel building and validation: the same arrays, report and first error for every
// thread count (the reference is the one-thread build, which is the sequential loop).
#include <catch2/catch.hpp>

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <algorithm>
#include <span>
#include <string>
#include <vector>

#include "reach/core/error.h"
#include "reach/model/grid_model.h"

using namespace reach;
using Catch::Matchers::Contains;

namespace {

// Two modes, coupled expression dynamics, a truncation that drops entries: every part of the
// report is exercised. `f0` is the first mode's x component.
GridModel model(const std::string& f0 = "x + 0.2 * y * u") {
  Grid grid({Axis::cells("x", 0, 2, 23), Axis::cells("y", -1, 1, 17), Axis::cells("z", 0, 1, 5)});
  Eigen::MatrixXd u(3, 1);
  u << -0.5, 0.0, 0.5;
  auto f = std::make_shared<ExpressionDynamics>(
      std::vector<std::string>{f0, "0.9 * y + 0.1 * z", "z"},
      std::vector<std::string>{"x", "y", "z"}, std::vector<std::string>{"u"});
  auto g = std::make_shared<AffineDynamics>(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.3, 0, 0),
                                            Eigen::Vector3d::Zero());
  GridModel m{grid,
              {Boundary::Absorb, Boundary::Saturate, Boundary::Periodic},
              {ModeModel{"a", f, GaussianNoise{Eigen::Vector3d(0.15, 0.2, 0.1)}},
               ModeModel{"b", g, GaussianNoise{Eigen::Vector3d(0.3, 0.1, 0.2)}}},
              ActionSpace::from_list({"l", "s", "r"}, {"u"}, u),
              {},
              1e-7};
  m.switches.push_back(
      ModeSwitch{0, 1,
                 std::make_shared<const Expression>("0.1 + 0.05 * x",
                                                    std::vector<std::string>{"x", "y", "z", "u"})});
  return m;
}

template <class T>
bool same(std::span<const T> a, std::span<const T> b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin());
}

}  // namespace

TEST_CASE("kernel building gives the same kernel on any number of threads", "[model][build]") {
  const GridModel m = model();
  const GridKernel one = build_grid_kernel(m, {}, 1);
  REQUIRE(one.report.dropped_entries > 0);  // the truncation is exercised
  // Up to 4 threads (more than the cores of the project machine): LLVM's libomp 14, which the
  // clang sanitizer pass links, loses a team's thread arrays when a team of 4 or fewer grows past
  // 4, and LeakSanitizer reports it (a 2-then-5-thread program shows it without libreach).
  for (int threads : {2, 3, 4}) {
    INFO(threads << " threads");
    const GridKernel many = build_grid_kernel(m, {}, threads);
    const TransitionKernel &a = *one.kernel, &b = *many.kernel;
    CHECK(same(a.row_group_start(), b.row_group_start()));
    CHECK(same(a.row_actions(), b.row_actions()));
    CHECK(same(a.row_start(), b.row_start()));
    CHECK(same(a.columns(), b.columns()));
    CHECK(same(a.values(), b.values()));  // bit for bit
    CHECK(many.report.total_dropped == one.report.total_dropped);
    CHECK(many.report.max_row_dropped == one.report.max_row_dropped);
    CHECK(many.report.dropped_entries == one.report.dropped_entries);
    CHECK(many.report.max_row_absorbed == one.report.max_row_absorbed);
    CHECK(a.deficit().worst_row == b.deficit().worst_row);
    CHECK(a.deficit().rows_with_deficit == b.deficit().rows_with_deficit);
  }
}

TEST_CASE("a parallel build reports the first failing row, as the sequential one",
          "[model][build]") {
  // log(x - 1.3) is NaN for x < 1.3: the first failing state is the first cell (x = 0.0435).
  const GridModel m = model("x + log(x - 1.3) * 0 + 0.1 * u");
  std::string sequential, parallel;
  try {
    build_grid_kernel(m, {}, 1);
  } catch (const ModelError& e) {
    sequential = e.what();
  }
  try {
    build_grid_kernel(m, {}, 2);
  } catch (const ModelError& e) {
    parallel = e.what();
  }
  CHECK_THAT(sequential, Contains("non-finite") && Contains("x = 0.0434783"));
  CHECK(parallel == sequential);
}

TEST_CASE("kernel validation reports the first bad state across its parallel blocks",
          "[model][kernel]") {
  // 10^4 states (3 validation blocks of 4096), one action each, a self-loop; rows at states
  // 9000 and 5000 sum above 1: the message must name 5000, the first in state order.
  const Index n = 10000;
  std::vector<Index> groups(n + 1), rows(n + 1);
  std::vector<ActionId> actions(n, 0);
  std::vector<StateId> cols(n);
  std::vector<Real> vals(n, 1.0);
  for (Index s = 0; s <= n; ++s)
    groups[static_cast<std::size_t>(s)] = rows[static_cast<std::size_t>(s)] = s;
  for (Index s = 0; s < n; ++s)
    cols[static_cast<std::size_t>(s)] = static_cast<StateId>(s);
  vals[9000] = 1.5;
  vals[5000] = 1.25;
  CHECK_THROWS_WITH(TransitionKernel::from_csr(n, 1, groups, actions, rows, cols, vals),
                    Contains("state 5000"));
  // Equal deficits in two blocks: the worst row is the first, as in one pass.
  vals[9000] = vals[5000] = 1.0;
  vals[8500] = vals[300] = 0.5;
  const auto k = TransitionKernel::from_csr(n, 1, groups, actions, rows, cols, vals);
  CHECK(k.deficit().worst_row == 300);
  CHECK(k.deficit().rows_with_deficit == 2);
}
