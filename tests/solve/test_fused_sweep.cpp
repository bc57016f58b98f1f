// SPDX-License-Identifier: Apache-2.0
// The fused, kind-specialised sweep of BackwardRecursion against its reference loop
// (SolverSettings::reference_sweep): the same values and policy bit for bit, for every
// combination of covering-function kinds, objective and direction, on 1 and 2 threads; on rows of
// mixed lengths (the general loop), of 14 to 40 entries (four-lane sums from 16) and on kernels
// whose rows all have L entries (the unrolled loops for L = 1..8, and L = 9, which has none).
#include <catch2/catch.hpp>

#include <algorithm>
#include <random>
#include <vector>

#include "reach/model/kernel_builder.h"
#include "reach/solve/backward_recursion.h"

using namespace reach;

namespace {

// 600 states; 1 to 4 enabled actions of 1 to 6 successors (or exactly `row_length`, or 14 to 40
// if it is -1: rows on both sides of the 16 entries where sums go to four lanes), some rows
// sub-stochastic.
std::shared_ptr<const TransitionKernel> random_kernel(Index row_length = 0) {
  const Index n = 600;
  std::mt19937_64 rng(static_cast<unsigned>(11 + row_length));
  std::uniform_int_distribution<Index> state(0, n - 1),
      len(row_length < 0 ? 14 : 1, row_length < 0 ? 40 : 6), actions(1, 4);
  std::uniform_real_distribution<Real> w(0.05, 1);
  KernelBuilder b(n, 4);
  for (Index s = 0; s < n; ++s) {
    const Index m = actions(rng);
    for (ActionId a = 0; a < static_cast<ActionId>(m); ++a) {
      b.add_row(s, a);
      std::vector<Index> ys;
      auto draw = [&] {  // a successor, kept unless already drawn
        Index y = state(rng);
        if (std::find(ys.begin(), ys.end(), y) == ys.end()) ys.push_back(y);
      };
      if (row_length > 0)
        while (static_cast<Index>(ys.size()) < row_length)
          draw();
      else
        for (Index i = len(rng); i > 0; --i)
          draw();
      std::vector<Real> p(ys.size());
      Real total = 0;
      for (auto& x : p)
        total += (x = w(rng));
      const Real scale = (s % 7 == 0 ? 0.9 : 1.0) / total;  // every 7th state leaks mass
      for (std::size_t i = 0; i < ys.size(); ++i)
        b.add_entry(ys[i], p[i] * scale);
    }
  }
  return std::make_shared<const TransitionKernel>(b.build());
}

CoveringFunction of_kind(CoveringFunction::Kind kind, Index n, unsigned seed, bool target) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<Real> u(0, 1);
  switch (kind) {
    case CoveringFunction::Kind::Constant:
      return CoveringFunction::constant(n, target ? 0.0 : 1.0);
    case CoveringFunction::Kind::Indicator: {
      std::vector<std::uint8_t> m(static_cast<std::size_t>(n));
      for (Index s = 0; s < n; ++s)
        m[static_cast<std::size_t>(s)] = target ? (s % 9 == 0) : (s % 9 == 0 || s % 5 != 1);
      return CoveringFunction::indicator(std::move(m));
    }
    case CoveringFunction::Kind::Dense:
      break;
  }
  std::vector<Real> p(static_cast<std::size_t>(n));
  for (Index s = 0; s < n; ++s)
    p[static_cast<std::size_t>(s)] =
        target ? (s % 9 == 0 ? 0.3 * u(rng) : 0.0) : (s % 9 == 0 ? 1.0 : u(rng));
  return CoveringFunction::dense(std::move(p));
}

void check_fused_equals_reference(const std::shared_ptr<const TransitionKernel>& kernel) {
  const Index n = kernel->num_states();
  using Kind = CoveringFunction::Kind;
  int cases = 0;
  for (Kind kt : {Kind::Constant, Kind::Indicator, Kind::Dense})
    for (Kind ks : {Kind::Constant, Kind::Indicator, Kind::Dense})
      for (Direction dir : {Direction::Sup, Direction::Inf})
        for (bool safety : {false, true}) {
          auto target = CoveringSequence::constant(of_kind(kt, n, 3, true));
          auto safe = CoveringSequence::constant(of_kind(ks, n, 5, false));
          const ReachAvoidProblem p = safety ? ReachAvoidProblem::safety(kernel, safe, 7, dir)
                                             : ReachAvoidProblem(kernel, target, safe, 7, dir);
          SolverSettings ref;
          ref.reference_sweep = true;
          const SolveResult r = solve(p, ref);
          for (int threads : {1, 2}) {
            SolverSettings fused;
            fused.threads = threads;
            const SolveResult f = solve(p, fused);
            bool same = true;
            for (Index k = 0; k <= 7; ++k)
              for (Index s = 0; s < n; ++s)
                same = same && f.value.stage(k)[static_cast<std::size_t>(s)] ==
                                   r.value.stage(k)[static_cast<std::size_t>(s)];
            for (Index k = 0; k < 7; ++k)
              for (Index s = 0; s < n; ++s)
                same = same && f.policy(k, s) == r.policy(k, s);
            INFO("target kind " << static_cast<int>(kt) << ", safe kind " << static_cast<int>(ks)
                                << (safety ? ", safety" : ", reach-avoid") << ", " << threads
                                << " threads");
            CHECK(same);
            CHECK(f.diagnostics.clamped_values == r.diagnostics.clamped_values);
          }
          ++cases;
        }
  CHECK(cases == 36);
}

}  // namespace

TEST_CASE("the fused sweep equals the reference loop bit for bit", "[solve][sweep]") {
  const auto kernel = random_kernel();
  REQUIRE(kernel->uniform_row_length() == 0);
  check_fused_equals_reference(kernel);
}

TEST_CASE("the sweep over long rows (four-lane sums) equals the reference loop bit for bit",
          "[solve][sweep]") {
  const auto kernel = random_kernel(-1);
  REQUIRE(kernel->uniform_row_length() == 0);
  check_fused_equals_reference(kernel);
}

TEST_CASE("the unrolled sweep for equal row lengths equals the reference loop bit for bit",
          "[solve][sweep]") {
  for (Index length = 1; length <= 9; ++length) {
    INFO(length << " successors per row");
    const auto kernel = random_kernel(length);
    REQUIRE(kernel->uniform_row_length() == length);
    check_fused_equals_reference(kernel);
  }
}
