// SPDX-License-Identifier: Apache-2.0
// The interval abstraction applied: the axis-by-axis O-maximisation of one bound's expectation,
// the mode level, and the two KernelOperator views.
#include <algorithm>
#include <cstdio>
#include <numeric>

#include "../core/first_error.h"
#include "interval_tables.h"
#include "reach/core/error.h"
#include "reach/core/threads.h"

namespace reach {

using detail::IntervalModeTables;

class IntervalAbstraction::Workspace final : public OperatorWorkspace {
 public:
  std::vector<Real> ping, pong, permuted, columns, mode_part;
  std::vector<std::int32_t> ascending, rank;
};

std::unique_ptr<OperatorWorkspace> IntervalAbstraction::make_workspace() const {
  Index largest_in = 0, largest_out = 0;
  for (const auto& t : modes_)
    for (const auto& level : t->levels) {
      const ContractionStep& L = level.shape;
      largest_in = std::max(largest_in, L.parent_size * L.cells * L.rem_size);
      largest_out = std::max(largest_out, L.src_size * L.rem_size);
    }
  auto w = std::make_unique<Workspace>();
  const auto cells = static_cast<std::size_t>(model_.grid.size());
  w->ping.resize(static_cast<std::size_t>(largest_out));
  w->pong.resize(static_cast<std::size_t>(largest_out));
  w->permuted.resize(cells);
  w->columns.resize(static_cast<std::size_t>(largest_in));
  w->ascending.resize(static_cast<std::size_t>(largest_in));
  w->rank.resize(static_cast<std::size_t>(largest_in));
  w->mode_part.resize(cells * static_cast<std::size_t>(model_.num_modes()));
  return w;
}

namespace {

// v (C order over the axes) laid out in contraction order, for the first step.
void permute_values(const Grid& grid, const std::vector<Index>& order, const Real* v, Real* out) {
  const Index d = grid.dimension();
  std::vector<Index> stride(static_cast<std::size_t>(d));
  Index s = 1;
  for (std::size_t t = order.size(); t-- > 0;) {
    stride[static_cast<std::size_t>(order[t])] = s;
    s *= grid.axis(order[t]).size();
  }
  Index idx[16] = {};
  Index at = 0;
  for (Index c = 0; c < grid.size(); ++c) {
    out[at] = v[c];
    for (Index j = d; j-- > 0;) {  // next cell, C order
      at += stride[static_cast<std::size_t>(j)];
      if (++idx[j] < grid.axis(j).size()) break;
      at -= stride[static_cast<std::size_t>(j)] * grid.axis(j).size();
      idx[j] = 0;
    }
  }
}

// Each column (parent, rest) of the step's input gathered contiguously and its cells sorted by
// value (ties by cell: the same order for any thread count). Sorting (value, cell) pairs keeps
// the comparisons in one cache line.
void sort_columns(const ContractionStep& L, const Real* in, Real* columns, std::int32_t* ascending,
                  std::int32_t* rank, int threads) {
  const Index n = L.cells, R = L.rem_size, count = L.parent_size * R;
  struct Entry {
    Real v;
    std::int32_t y;
  };
  detail::FirstError error;  // nothing may leave the OpenMP region (issue 30)
#ifdef REACH_HAVE_OPENMP
#pragma omp parallel num_threads(worker_threads(threads)) if (count > 16)
#endif
  {
    std::vector<Entry> entries;
    error.run(-1, [&] { entries.resize(static_cast<std::size_t>(n)); });  // the one allocation
#ifdef REACH_HAVE_OPENMP
#pragma omp for schedule(static)
#endif
    for (Index col = 0; col < count; ++col) {
      if (static_cast<Index>(entries.size()) != n) continue;  // it failed: rethrown below
      const Index p = col / R, r = col % R;
      Real* v = columns + col * n;
      for (Index y = 0; y < n; ++y) {
        v[y] = in[(p * n + y) * R + r];
        entries[static_cast<std::size_t>(y)] = {v[y], static_cast<std::int32_t>(y)};
      }
      std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
        return a.v < b.v || (a.v == b.v && a.y < b.y);
      });
      std::int32_t* order = ascending + col * n;
      std::int32_t* rk = rank + col * n;
      for (Index k = 0; k < n; ++k) {
        order[k] = entries[static_cast<std::size_t>(k)].y;
        rk[order[k]] = static_cast<std::int32_t>(k);
      }
    }
  }
  error.rethrow();
}

// The O-maximisation of one small interval set (the modes), by insertion order of values.
Real mode_walk(BoundSide side, const Real* lo, const Real* hi, const Real* e, Index Q) {
  Index order[64];
  Index k = 0;
  Real sum = 0, mass = 0, upper = 0;
  for (Index to = 0; to < Q; ++to) {
    if (hi[to] <= 0) continue;
    sum += lo[to] * e[to];
    mass += lo[to];
    upper += hi[to];
    Index i = k++;
    while (i > 0 && e[order[i - 1]] > e[to]) {
      order[i] = order[i - 1];
      --i;
    }
    order[i] = to;
  }
  Real r = 1 - mass;
  for (Index i = 0; i < k && r > 0; ++i) {
    const Index to = side == BoundSide::Lower ? order[i] : order[k - 1 - i];
    const Real take = std::min(hi[to] - lo[to], r);
    sum += take * e[to];
    r -= take;
  }
  if (side == BoundSide::Upper && r > 0) sum += r;  // unplaceable mass (rounding): valued 1
  const Real margin = detail::o_margin(k, upper);
  return side == BoundSide::Lower ? std::max<Real>(0, sum - margin)
                                  : std::min<Real>(1, sum + margin);
}

}  // namespace

void IntervalAbstraction::spatial(const IntervalModeTables& t, BoundSide side, ActionId a,
                                  const Real* v, Real* out, Workspace& work, int threads) const {
  const Grid& grid = model_.grid;
  const Real* in = v;
  if (!std::is_sorted(options_.order.begin(), options_.order.end())) {
    permute_values(grid, options_.order, v, work.permuted.data());
    in = work.permuted.data();
  }
  for (std::size_t k = 0; k < t.levels.size(); ++k) {
    const ContractionStep& L = t.levels[k].shape;
    const detail::IntervalTable& tb = t.levels[k].per_action[a];
    const bool last = k + 1 == t.levels.size();
    Real* dst = last && t.indexed_by_cell ? out : (k % 2 == 0 ? work.ping : work.pong).data();
    sort_columns(L, in, work.columns.data(), work.ascending.data(), work.rank.data(), threads);
    const Index n = L.cells, R = L.rem_size;
    // Chunks of about 4096 O-maximisations (a step with many remaining cells has few states).
    const Index chunk_states = std::max<Index>(1, 4096 / R);
    const Index chunks = (L.src_size + chunk_states - 1) / chunk_states;
#ifdef REACH_HAVE_OPENMP
#pragma omp parallel for schedule(dynamic) num_threads(worker_threads(threads)) if (chunks > 1)
#endif
    for (Index chunk = 0; chunk < chunks; ++chunk) {
      const Index s_begin = chunk * chunk_states;
      const Index s_end = std::min(L.src_size, s_begin + chunk_states);
      StepOdometer at(L, s_begin);
      for (Index s = s_begin; s < s_end; ++s, at.advance()) {
        const Index parent = at.parent();
        const auto ru = static_cast<std::size_t>(at.row());
        const Real* lo = tb.lo.data() + tb.start[ru];
        const Real* hi = tb.hi.data() + tb.start[ru];
        for (Index r = 0; r < R; ++r) {
          const Index col = (parent * R + r) * n;
          const detail::SortedColumn column{work.columns.data() + col, work.ascending.data() + col,
                                            work.rank.data() + col, n};
          dst[s * R + r] = side == BoundSide::Lower
                               ? detail::o_walk<BoundSide::Lower>(
                                     lo, hi, tb.first[ru], tb.len[ru], tb.out_lo[ru], tb.out_hi[ru],
                                     tb.rest[ru], tb.lower_mass[ru], tb.margin[ru], column)
                               : detail::o_walk<BoundSide::Upper>(
                                     lo, hi, tb.first[ru], tb.len[ru], tb.out_lo[ru], tb.out_hi[ru],
                                     tb.rest[ru], tb.lower_mass[ru], tb.margin[ru], column);
        }
      }
    }
    in = dst;
  }
  // f ignores some axes entirely: every cell reads the entry of its src coordinates.
  if (!t.indexed_by_cell) broadcast_to_cells(grid, t.final_stride, in, out);
}

void IntervalAbstraction::expectation(BoundSide side, ActionId a, const Real* v, Real* out,
                                      OperatorWorkspace* scratch, int threads) const {
  REACH_THROW_UNLESS(dynamic_cast<Workspace*>(scratch) != nullptr, ModelError,
                     "interval abstraction: expectation needs the workspace of make_workspace()");
  Workspace& work = *static_cast<Workspace*>(scratch);
  const Index cells = model_.grid.size(), Q = model_.num_modes();
  for (Index q = 0; q < Q; ++q) {
    const IntervalModeTables& t = *modes_[static_cast<std::size_t>(q)];
    Real* o = out + q * cells;
    if (t.w_lo.empty()) {
      spatial(t, side, a, v + q * cells, o, work, threads);
      continue;
    }
    // Each target mode's spatial bound under q's dynamics, then the modes' interval set.
    const auto& wl = t.w_lo[a];
    const auto& wh = t.w_hi[a];
    for (Index to = 0; to < Q; ++to) {
      bool reached = false;
      for (Index c = 0; c < cells && !reached; ++c)
        reached = wh[static_cast<std::size_t>(c * Q + to)] > 0;
      if (reached)
        spatial(t, side, a, v + to * cells, work.mode_part.data() + to * cells, work, threads);
    }
    Real e[64];
    for (Index c = 0; c < cells; ++c) {
      for (Index to = 0; to < Q; ++to)
        e[to] = wh[static_cast<std::size_t>(c * Q + to)] > 0
                    ? work.mode_part[static_cast<std::size_t>(to * cells + c)]
                    : 0;
      o[c] = mode_walk(side, wl.data() + c * Q, wh.data() + c * Q, e, Q);
    }
  }
}

namespace {

// One bound of the interval abstraction as a KernelOperator.
class IntervalView final : public KernelOperator {
 public:
  IntervalView(std::shared_ptr<const IntervalAbstraction> a, BoundSide side)
      : abs_(std::move(a)), side_(side) {}

  std::string storage() const override {
    return side_ == BoundSide::Lower ? "interval_lower" : "interval_upper";
  }
  Index num_states() const override { return abs_->model().num_states(); }
  Index num_actions() const override { return abs_->model().actions.size(); }
  RowGroups row_groups() const override { return RowGroups::uniform(num_states(), num_actions()); }
  // Its rows are interval sets, not distributions: leaving the grid is a successor of value 0.
  const KernelDeficit& deficit() const override { return none_; }
  double stored_bytes() const override { return abs_->report().table_bytes; }
  std::string summary() const override {
    char line[200];
    std::snprintf(line, sizeof line,
                  "interval abstraction (%s bound): %.1f MiB of per-axis interval tables, %.3g "
                  "O-maximisations a sweep",
                  side_ == BoundSide::Lower ? "lower" : "upper", stored_bytes() / (1 << 20),
                  abs_->report().walks_per_sweep);
    return line;
  }
  std::unique_ptr<OperatorWorkspace> make_workspace() const override;
  void optimise(StateBlock block, Direction direction, const Real* v, Real* best, ActionId* arg,
                OperatorWorkspace* work, int threads) const override;
  void evaluate(StateBlock block, const ActionId* actions, const Real* v, Real* out,
                OperatorWorkspace* work, int threads) const override;
  void stage(const StageCoefficients& c, Direction direction, const Real* next, Real* out,
             ActionId* policy, OperatorWorkspace* work, int threads, std::span<Real> scratch_best,
             std::span<ActionId> scratch_arg, ClampStats& clamps) const override;
  RowView row(Index, RowBuffer&) const override {
    throw UnsupportedError(
        "an interval abstraction has no rows: its transition probabilities are intervals");
  }
  double materialized_bytes() const override { return 0; }
  std::shared_ptr<const TransitionKernel> materialize(double) const override {
    throw UnsupportedError("an interval abstraction is not a matrix: it cannot be materialized");
  }

 private:
  std::shared_ptr<const IntervalAbstraction> abs_;
  BoundSide side_;
  KernelDeficit none_;
};

// The abstraction's workspace and one action's expectations for every state.
class ViewWorkspace final : public OperatorWorkspace {
 public:
  std::unique_ptr<OperatorWorkspace> inner;
  std::vector<Real> h;
};

ViewWorkspace& view_workspace(OperatorWorkspace* w) {
  REACH_THROW_UNLESS(dynamic_cast<ViewWorkspace*>(w) != nullptr, ModelError,
                     "interval abstraction: a sweep needs the workspace of make_workspace()");
  return *static_cast<ViewWorkspace*>(w);
}

std::unique_ptr<OperatorWorkspace> IntervalView::make_workspace() const {
  auto w = std::make_unique<ViewWorkspace>();
  w->inner = abs_->make_workspace();
  w->h.resize(static_cast<std::size_t>(num_states()));
  return w;
}

void IntervalView::optimise(StateBlock block, Direction direction, const Real* v, Real* best,
                            ActionId* arg, OperatorWorkspace* scratch, int threads) const {
  // Each action's bound for every state, then the optimum and the lowest optimal action (the
  // tie-break of every operator).
  ViewWorkspace& work = view_workspace(scratch);
  const Index len = block.end - block.begin;
  for (ActionId a = 0; a < static_cast<ActionId>(num_actions()); ++a) {
    abs_->expectation(side_, a, v, work.h.data(), work.inner.get(), threads);
    const Real* hb = work.h.data() + block.begin;
    if (a == 0) {
      std::copy(hb, hb + len, best);
      std::fill(arg, arg + len, 0);
      continue;
    }
    keep_better(direction, a, hb, best, arg, len, worker_threads(threads));
  }
}

void IntervalView::evaluate(StateBlock block, const ActionId* actions, const Real* v, Real* out,
                            OperatorWorkspace* scratch, int threads) const {
  ViewWorkspace& work = view_workspace(scratch);
  evaluate_by_actions(
      block, actions, num_actions(),
      [&](ActionId a, Real* h) { abs_->expectation(side_, a, v, h, work.inner.get(), threads); },
      work.h.data(), out);
}

void IntervalView::stage(const StageCoefficients& c, Direction direction, const Real* next,
                         Real* out, ActionId* policy, OperatorWorkspace* work, int threads,
                         std::span<Real> scratch_best, std::span<ActionId> scratch_arg,
                         ClampStats& clamps) const {
  (void)clamps;  // the bounds are clamped by construction, not for rows that sum above 1
  const Index n = num_states();
  optimise({0, n}, direction, next, scratch_best.data(), scratch_arg.data(), work, threads);
  detail::combine_bound_stage(side_, c, scratch_best.data(), scratch_arg.data(), out, policy, n);
}

}  // namespace

std::shared_ptr<const KernelOperator> IntervalAbstraction::view(BoundSide side) const {
  return std::make_shared<const IntervalView>(shared_from_this(), side);
}

}  // namespace reach
