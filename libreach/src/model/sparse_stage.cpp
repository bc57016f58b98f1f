// SPDX-License-Identifier: Apache-2.0
// TransitionKernel as a KernelOperator: the reference loops (optimise, evaluate) and the fused
// stage of the recursion, bit for bit the same values (model/kernel_operator.h).
#include <algorithm>
#include <cstdio>

#include "reach/core/error.h"
#include "reach/core/probability.h"
#include "reach/model/transition_kernel.h"

namespace reach {

void TransitionKernel::optimise(StateBlock block, Direction direction, const Real* v, Real* best,
                                ActionId* arg, OperatorWorkspace*, int threads) const {
  const bool sup = direction == Direction::Sup;
#ifdef REACH_HAVE_OPENMP
#pragma omp parallel for schedule(static) num_threads(threads)
#endif
  for (Index s = block.begin; s < block.end; ++s) {
    // Rows come in increasing action id and only a strict improvement replaces the incumbent:
    // ties go to the lowest action id.
    Index best_row = group_begin(s);
    Real b = expectation(best_row, v);
    for (Index r = best_row + 1; r < group_end(s); ++r) {
      const Real h = expectation(r, v);
      if (sup ? h > b : h < b) {
        b = h;
        best_row = r;
      }
    }
    best[s - block.begin] = b;
    arg[s - block.begin] = row_action(best_row);
  }
  (void)threads;
}

void TransitionKernel::evaluate(StateBlock block, const ActionId* actions, const Real* v, Real* out,
                                OperatorWorkspace*, int threads) const {
  for (Index s = block.begin; s < block.end; ++s) {
    const ActionId a = actions[s - block.begin];
    REACH_THROW_UNLESS(find_row(s, a) >= 0, ModelError,
                       "action " << a << " is not enabled in state " << s);
  }
#ifdef REACH_HAVE_OPENMP
#pragma omp parallel for schedule(static) num_threads(threads)
#endif
  for (Index s = block.begin; s < block.end; ++s)
    out[s - block.begin] = expectation(find_row(s, actions[s - block.begin]), v);
  (void)threads;
}

std::string TransitionKernel::summary() const {
  char line[160];
  std::snprintf(line, sizeof line, "%lld rows, %lld nonzeros (%.1f MiB)",
                static_cast<long long>(num_rows()), static_cast<long long>(num_nonzeros()),
                static_cast<double>(memory_bytes()) / (1024.0 * 1024.0));
  return line;
}

std::shared_ptr<const TransitionKernel> TransitionKernel::materialize(double) const {
  if (auto self = weak_from_this().lock()) return self;
  return std::make_shared<const TransitionKernel>(*this);
}

namespace {

// p(x) read with the kind fixed at compile time (no switch per state in the hot loop).
template <CoveringFunction::Kind K>
struct CoverAt {
  Real c;
  const std::uint8_t* member;
  const Real* dense;
  explicit CoverAt(const CoveringFunction& f)
      : c(f.constant_value()), member(f.indicator_data()), dense(f.dense_data()) {}
  Real operator[](Index s) const {
    if constexpr (K == CoveringFunction::Kind::Constant)
      return c;
    else if constexpr (K == CoveringFunction::Kind::Indicator)
      return member[s] ? 1.0 : 0.0;
    else
      return dense[s];
  }
};

// One row's expectation. RowLength > 0 says every row of the kernel has exactly that many
// entries, so row r starts at entry RowLength * r: no row offsets are read and the entry loop
// is unrolled (with the selects below, 1.2-1.5x the plain loop on both MDPs of bench/,
// docs/performance.md). Either way every sum is the same terms added in the same order as
// TransitionKernel::expectation (rows of 16 or more in the four lanes of detail::row_dot), so
// the values are the same bit for bit.
template <int RowLength>
[[gnu::always_inline]] inline Real row_expectation(Index r, const Index* row, const StateId* col,
                                                   const Real* val, const Real* next) {
  Real h = 0;
  if constexpr (RowLength > 0) {
    const Index e = r * RowLength;
    for (int i = 0; i < RowLength; ++i)
      h += val[e + i] * next[col[e + i]];
  } else {
    h = detail::row_dot(val, col, row[r], row[r + 1], next);
  }
  return h;
}

// The optimum over the rows [first, end) of one state: the first row as the incumbent and only
// a strict improvement replacing it (ties go to the lowest action id).
template <int RowLength, bool Sup>
[[gnu::always_inline]] inline Index best_row_of(Index first, Index end, const Index* row,
                                                const StateId* col, const Real* val,
                                                const Real* next, Real& best) {
  Index best_row = first;
  best = row_expectation<RowLength>(first, row, col, val, next);
  for (Index r = first + 1; r < end; ++r) {
    const Real h = row_expectation<RowLength>(r, row, col, val, next);
    // Selects, not a branch: which row wins is data-dependent and mispredicts.
    const bool better = Sup ? h > best : h < best;
    best = better ? h : best;
    best_row = better ? r : best_row;
  }
  return best_row;
}

// Row lengths with an unrolled loop (1 to 8 successors per row covers the usual fixed-branching
// models); any other kernel takes the general loop.
template <bool Sup>
[[gnu::always_inline]] inline Index best_row_dispatch(Index row_length, Index first, Index end,
                                                      const Index* row, const StateId* col,
                                                      const Real* val, const Real* next,
                                                      Real& best) {
  switch (row_length) {
    case 1:
      return best_row_of<1, Sup>(first, end, row, col, val, next, best);
    case 2:
      return best_row_of<2, Sup>(first, end, row, col, val, next, best);
    case 3:
      return best_row_of<3, Sup>(first, end, row, col, val, next, best);
    case 4:
      return best_row_of<4, Sup>(first, end, row, col, val, next, best);
    case 5:
      return best_row_of<5, Sup>(first, end, row, col, val, next, best);
    case 6:
      return best_row_of<6, Sup>(first, end, row, col, val, next, best);
    case 7:
      return best_row_of<7, Sup>(first, end, row, col, val, next, best);
    case 8:
      return best_row_of<8, Sup>(first, end, row, col, val, next, best);
    default:
      return best_row_of<0, Sup>(first, end, row, col, val, next, best);
  }
}

// The fused stage: per state, every row's expectation, the optimum, its action and V_k in one
// pass over the row group. (Software prefetching of the successors a few states ahead was
// measured slower on both MDPs of bench/, docs/performance.md.) The same arithmetic in the same
// order as stage_by_optimise: the values are bit for bit the same.
template <CoveringFunction::Kind KA, CoveringFunction::Kind KU, bool Sup>
void fused_stage(const TransitionKernel& kernel, const StageCoefficients& c, const Real* next,
                 Real* out, ActionId* policy_out, int threads, ClampStats& stats) {
  const CoverAt<KA> reach_now(c.reach_now);
  const CoverAt<KU> upper(c.continue_upper);
  const Index* group = kernel.row_group_start().data();
  const Index* row = kernel.row_start().data();
  const ActionId* action = kernel.row_actions().data();
  const StateId* col = kernel.columns().data();
  const Real* val = kernel.values().data();
  const Index n = kernel.num_states();
  const Index row_length = kernel.uniform_row_length();
  Real largest = 0;
  Index count = 0;
#ifdef REACH_HAVE_OPENMP
#pragma omp parallel for schedule(static) num_threads(threads) reduction(max : largest) \
    reduction(+ : count)
#endif
  for (Index s = 0; s < n; ++s) {
    const Real a = reach_now[s];
    const Real b = upper[s] - reach_now[s];
    Index best_row = group[s];
    Real best = 0;
    if (b > 0)
      best_row =
          best_row_dispatch<Sup>(row_length, group[s], group[s + 1], row, col, val, next, best);
    Real excess = 0;
    const Real v = clamp_probability(a + b * best, excess);
    if (excess > 0) {
      ++count;
      if (excess > largest) largest = excess;
    }
    out[s] = v;
    if (policy_out) policy_out[s] = action[best_row];
  }
  (void)threads;
  stats.merge(ClampStats{largest, count});
}

template <CoveringFunction::Kind KA, CoveringFunction::Kind KU>
void fused_stage_direction(const TransitionKernel& kernel, const StageCoefficients& c,
                           Direction direction, const Real* next, Real* out, ActionId* policy,
                           int threads, ClampStats& stats) {
  if (direction == Direction::Sup)
    fused_stage<KA, KU, true>(kernel, c, next, out, policy, threads, stats);
  else
    fused_stage<KA, KU, false>(kernel, c, next, out, policy, threads, stats);
}

template <CoveringFunction::Kind KA>
void fused_stage_upper(const TransitionKernel& kernel, const StageCoefficients& c,
                       Direction direction, const Real* next, Real* out, ActionId* policy,
                       int threads, ClampStats& stats) {
  using Kind = CoveringFunction::Kind;
  switch (c.continue_upper.kind()) {
    case Kind::Constant:
      return fused_stage_direction<KA, Kind::Constant>(kernel, c, direction, next, out, policy,
                                                       threads, stats);
    case Kind::Indicator:
      return fused_stage_direction<KA, Kind::Indicator>(kernel, c, direction, next, out, policy,
                                                        threads, stats);
    case Kind::Dense:
      return fused_stage_direction<KA, Kind::Dense>(kernel, c, direction, next, out, policy,
                                                    threads, stats);
  }
}

}  // namespace

void TransitionKernel::stage(const StageCoefficients& c, Direction direction, const Real* next,
                             Real* out, ActionId* policy, OperatorWorkspace*, int threads,
                             std::span<Real>, std::span<ActionId>, ClampStats& clamps) const {
  using Kind = CoveringFunction::Kind;
  switch (c.reach_now.kind()) {
    case Kind::Constant:
      return fused_stage_upper<Kind::Constant>(*this, c, direction, next, out, policy, threads,
                                               clamps);
    case Kind::Indicator:
      return fused_stage_upper<Kind::Indicator>(*this, c, direction, next, out, policy, threads,
                                                clamps);
    case Kind::Dense:
      return fused_stage_upper<Kind::Dense>(*this, c, direction, next, out, policy, threads,
                                            clamps);
  }
}

}  // namespace reach
