// SPDX-License-Identifier: Apache-2.0
// Maximal end components (Baier and Katoen, Algorithm 47; de Alfaro 1997): repeatedly split
// the Maybe states into strongly connected components over the rows that stay inside them,
// dropping rows that leave their component and states left with none.
#include <algorithm>

#include "reverse_graph.h"

namespace reach::detail {

namespace {

// Strongly connected components of the Maybe states over the active rows (iterative Tarjan).
Index strongly_connected(const TransitionKernel& k, const std::vector<char>& alive,
                         const std::vector<char>& active, std::vector<Index>& scc) {
  const Index n = k.num_states();
  const auto cols = k.columns();
  std::vector<Index> index(static_cast<std::size_t>(n), -1), low(static_cast<std::size_t>(n), 0);
  std::vector<char> on_stack(static_cast<std::size_t>(n), 0);
  std::vector<Index> stack;
  struct Frame {
    Index state, row, entry;
  };
  std::vector<Frame> call;
  Index counter = 0, components = 0;
  scc.assign(static_cast<std::size_t>(n), -1);
  for (Index root = 0; root < n; ++root) {
    if (!alive[static_cast<std::size_t>(root)] || index[static_cast<std::size_t>(root)] >= 0)
      continue;
    auto enter = [&](Index s) {
      index[static_cast<std::size_t>(s)] = low[static_cast<std::size_t>(s)] = counter++;
      stack.push_back(s);
      on_stack[static_cast<std::size_t>(s)] = 1;
      call.push_back({s, k.group_begin(s), -1});
    };
    enter(root);
    while (!call.empty()) {
      Frame& f = call.back();
      bool descended = false;
      while (f.row < k.group_end(f.state)) {
        if (!active[static_cast<std::size_t>(f.row)]) {
          ++f.row;
          f.entry = -1;
          continue;
        }
        if (f.entry < 0) f.entry = k.row_begin(f.row);
        if (f.entry >= k.row_end(f.row)) {
          ++f.row;
          f.entry = -1;
          continue;
        }
        const Index y = cols[static_cast<std::size_t>(f.entry++)];
        if (!alive[static_cast<std::size_t>(y)]) continue;
        if (index[static_cast<std::size_t>(y)] < 0) {
          enter(y);
          descended = true;
          break;
        }
        if (on_stack[static_cast<std::size_t>(y)])
          low[static_cast<std::size_t>(f.state)] =
              std::min(low[static_cast<std::size_t>(f.state)], index[static_cast<std::size_t>(y)]);
      }
      if (descended) continue;
      const Index s = f.state;
      call.pop_back();
      if (!call.empty())
        low[static_cast<std::size_t>(call.back().state)] = std::min(
            low[static_cast<std::size_t>(call.back().state)], low[static_cast<std::size_t>(s)]);
      if (low[static_cast<std::size_t>(s)] == index[static_cast<std::size_t>(s)]) {
        Index y;
        do {
          y = stack.back();
          stack.pop_back();
          on_stack[static_cast<std::size_t>(y)] = 0;
          scc[static_cast<std::size_t>(y)] = components;
        } while (y != s);
        ++components;
      }
    }
  }
  return components;
}

}  // namespace

EndComponents maximal_end_components(const TransitionKernel& k, const std::vector<Index>& maybe) {
  const Index n = k.num_states();
  const auto cols = k.columns();
  std::vector<char> alive(static_cast<std::size_t>(n), 0);
  std::vector<char> active(static_cast<std::size_t>(k.num_rows()), 0);
  for (Index s : maybe)
    alive[static_cast<std::size_t>(s)] = 1;
  // Rows that may stay among the Maybe states: no deficit, every successor a Maybe state.
  for (Index s : maybe)
    for (Index r = k.group_begin(s); r < k.group_end(s); ++r) {
      bool stays = 1 - k.row_sum(r) <= kRowSumTolerance;
      for (Index e = k.row_begin(r); stays && e < k.row_end(r); ++e)
        stays = alive[cols[static_cast<std::size_t>(e)]] != 0;
      active[static_cast<std::size_t>(r)] = stays;
    }
  std::vector<Index> scc;
  for (bool changed = true; changed;) {
    changed = false;
    strongly_connected(k, alive, active, scc);
    for (Index s : maybe) {
      if (!alive[static_cast<std::size_t>(s)]) continue;
      bool any = false;
      for (Index r = k.group_begin(s); r < k.group_end(s); ++r) {
        if (!active[static_cast<std::size_t>(r)]) continue;
        bool inside = true;
        for (Index e = k.row_begin(r); inside && e < k.row_end(r); ++e) {
          const StateId y = cols[static_cast<std::size_t>(e)];
          inside = alive[y] && scc[y] == scc[static_cast<std::size_t>(s)];
        }
        if (!inside) {
          active[static_cast<std::size_t>(r)] = 0;
          changed = true;
        } else {
          any = true;
        }
      }
      if (!any) {
        alive[static_cast<std::size_t>(s)] = 0;
        changed = true;
      }
    }
  }
  EndComponents ec;
  ec.component.assign(static_cast<std::size_t>(n), -1);
  ec.internal = std::move(active);
  std::vector<Index> renumber;
  Index components = strongly_connected(k, alive, ec.internal, scc);
  renumber.assign(static_cast<std::size_t>(components), -1);
  for (Index s : maybe)
    if (alive[static_cast<std::size_t>(s)]) {
      Index& c = renumber[static_cast<std::size_t>(scc[static_cast<std::size_t>(s)])];
      if (c < 0) c = ec.count++;
      ec.component[static_cast<std::size_t>(s)] = c;
    }
  return ec;
}

}  // namespace reach::detail
