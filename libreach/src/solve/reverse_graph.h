// SPDX-License-Identifier: Apache-2.0
// Internals of the unbounded solvers: the kernel seen backwards, and the graph analysis.
#pragma once

#include <deque>
#include <span>
#include <vector>

#include "reach/core/error.h"
#include "reach/solve/unbounded.h"

namespace reach::detail {

// The kernel's rows seen backwards: for each state y, the rows with an entry to y.
struct ReverseGraph {
  std::vector<Index> start;          // n + 1
  std::vector<std::uint32_t> rows;   // nnz
  std::vector<std::uint32_t> owner;  // per row: its state
  std::vector<char> leaks;           // per row: deficit > kRowSumTolerance

  explicit ReverseGraph(const TransitionKernel& k) {
    const Index n = k.num_states();
    REACH_THROW_UNLESS(k.num_rows() < (Index{1} << 32), UnsupportedError,
                       "unbounded solvers: more than 2^32 rows");
    start.assign(static_cast<std::size_t>(n) + 1, 0);
    const auto cols = k.columns();
    for (StateId c : cols)
      ++start[c + 1];
    for (Index s = 0; s < n; ++s)
      start[static_cast<std::size_t>(s) + 1] += start[static_cast<std::size_t>(s)];
    rows.resize(cols.size());
    owner.resize(static_cast<std::size_t>(k.num_rows()));
    leaks.resize(static_cast<std::size_t>(k.num_rows()));
    std::vector<Index> fill(start.begin(), start.end() - 1);
    for (Index s = 0; s < n; ++s)
      for (Index r = k.group_begin(s); r < k.group_end(s); ++r) {
        owner[static_cast<std::size_t>(r)] = static_cast<std::uint32_t>(s);
        leaks[static_cast<std::size_t>(r)] = 1 - k.row_sum(r) > kRowSumTolerance;
        for (Index e = k.row_begin(r); e < k.row_end(r); ++e)
          rows[static_cast<std::size_t>(fill[cols[static_cast<std::size_t>(e)]]++)] =
              static_cast<std::uint32_t>(r);
      }
  }
  /// The backward search every graph analysis runs: breadth first from the states in `queue`
  /// (marked by the caller), offering each predecessor row r of a state taken from the queue to
  /// visit(r, s), s the row's state; visit marks s and returns true to put it in the queue.
  template <class Visit>
  void search_backwards(std::deque<Index>& queue, Visit&& visit) const {
    while (!queue.empty()) {
      const Index y = queue.front();
      queue.pop_front();
      for_each_predecessor_row(y, [&](Index r) {
        const Index s = owner[static_cast<std::size_t>(r)];
        if (visit(r, s)) queue.push_back(s);
      });
    }
  }
  template <class F>
  void for_each_predecessor_row(Index y, F&& f) const {
    for (Index i = start[static_cast<std::size_t>(y)]; i < start[static_cast<std::size_t>(y) + 1];
         ++i)
      f(static_cast<Index>(rows[static_cast<std::size_t>(i)]));
  }
};

// Maximal end components among the Maybe states (for sup): class id per state (-1: in none)
// and per row whether it stays inside its state's component.
struct EndComponents {
  std::vector<Index> component;  // per state
  std::vector<char> internal;    // per row
  Index count = 0;
};

/// The maximal end components among `maybe` (ascending states): collapsed for sup by interval
/// iteration, whose upper bound would otherwise stay at 1 inside them (end_components.cpp).
EndComponents maximal_end_components(const TransitionKernel& k, const std::vector<Index>& maybe);

/// The graph analysis on a prepared reverse graph (analyse_unbounded_reach builds one).
ReachGraphAnalysis analyse(const TransitionKernel& k, const ReverseGraph& g,
                           std::span<const char> b, std::span<const char> a, Direction d,
                           bool sink_is_target);

}  // namespace reach::detail
