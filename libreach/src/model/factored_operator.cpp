// SPDX-License-Identifier: Apache-2.0
// FactoredKernel's KernelOperator calls that are not the contraction itself: the optimum over
// the actions, policy evaluation and one row multiplied out.
#include <algorithm>
#include <cstdio>

#include "factored_tables.h"
#include "reach/core/error.h"
#include "reach/core/threads.h"

namespace reach {

void FactoredKernel::optimise(StateBlock block, Direction direction, const Real* v, Real* best,
                              ActionId* arg, OperatorWorkspace* scratch, int threads) const {
  // Each action's expectations over all states, then the optimum and the lowest optimal action
  // per state (actions in increasing id, strict improvement only: the tie-break of the rows).
  auto& work = *static_cast<Workspace*>(scratch);
  const bool whole = block.begin == 0 && block.end == num_states();
  const Index len = block.end - block.begin;
  for (ActionId a = 0; a < static_cast<ActionId>(num_actions()); ++a) {
    const bool first = a == 0;
    Real* h = first && whole ? best : work.h.data();
    expectation(a, v, h, scratch, threads);
    const Real* hb = h == best ? best : work.h.data() + block.begin;
    if (first) {
      if (!whole) std::copy(hb, hb + len, best);
      std::fill(arg, arg + len, 0);
      continue;
    }
    keep_better(direction, a, hb, best, arg, len, worker_threads(threads));
  }
}

void FactoredKernel::evaluate(StateBlock block, const ActionId* actions, const Real* v, Real* out,
                              OperatorWorkspace* scratch, int threads) const {
  auto& work = *static_cast<Workspace*>(scratch);
  evaluate_by_actions(
      block, actions, num_actions(),
      [&](ActionId a, Real* h) { expectation(a, v, h, scratch, threads); }, work.h.data(), out);
}

Index FactoredKernel::factor_row(const ModeTables& t, Index i, const Index* idx) const {
  Index r = 0;
  for (Index j : t.levels[static_cast<std::size_t>(i)].shape.deps)
    r = r * model_.grid.axis(j).size() + idx[j];
  return r;
}

RowView FactoredKernel::row(Index r, RowBuffer& buffer) const {
  // Row (x, a), x = (q, c): the product of axis i's factor band at c, times the probability of
  // each mode the row switches to; columns ascending (modes, then cells in C order).
  const Index m = num_actions();
  const Index x = r / m;
  const auto a = static_cast<std::size_t>(r % m);
  const Grid& grid = model_.grid;
  const Index d = grid.dimension(), cells = grid.size();
  const Index q = x / cells, c = x % cells;
  const ModeTables& t = *modes_[static_cast<std::size_t>(q)];
  Index idx[16], lo[16], len[16];
  const Real* p[16];
  Index rest = c;
  for (Index j = d; j-- > 0;) {
    idx[j] = rest % grid.axis(j).size();
    rest /= grid.axis(j).size();
  }
  for (Index i = 0; i < d; ++i) {
    const auto& tb = t.levels[static_cast<std::size_t>(i)].per_action[a];
    const auto fr = static_cast<std::size_t>(factor_row(t, i, idx));
    lo[i] = tb.lo[fr];
    len[i] = tb.len[fr];
    p[i] = tb.p.data() + tb.start[fr];
  }
  buffer.columns.clear();
  buffer.values.clear();
  auto append_spatial = [&](Index to, Real weight) {
    for (Index i = 0; i < d; ++i)
      if (len[i] == 0) return;
    Index k[16] = {};
    while (true) {
      Real value = weight;
      Index flat = 0;
      for (Index i = 0; i < d; ++i) {
        value *= p[i][k[i]];
        flat = flat * grid.axis(i).size() + lo[i] + k[i];
      }
      if (value != 0) {
        buffer.columns.push_back(static_cast<StateId>(to * cells + flat));
        buffer.values.push_back(value);
      }
      Index i = d;
      while (i-- > 0 && ++k[i] == len[i])
        k[i] = 0;
      if (i < 0) break;
    }
  };
  if (t.weights.empty()) {
    append_spatial(q, 1.0);
  } else {
    const Index Q = model_.num_modes();
    const auto& w = t.weights[a];
    for (Index to = 0; to < Q; ++to)
      if (const Real wt = w[static_cast<std::size_t>(c * Q + to)]; wt != 0) append_spatial(to, wt);
  }
  return {buffer.columns, buffer.values};
}

std::string FactoredKernel::summary() const {
  char line[200];
  std::snprintf(line, sizeof line,
                "factored kernel: %.1f MiB of tables, %.3g multiply-adds a sweep, exact (nothing "
                "truncated)",
                table_bytes() / (1024.0 * 1024.0), multiply_adds_per_sweep());
  return line;
}

}  // namespace reach
