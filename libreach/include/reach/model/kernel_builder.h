// SPDX-License-Identifier: Apache-2.0
// Incremental construction of a TransitionKernel.
//
// Two ways in:
//   * in order: add_row(s, a) with states non-decreasing and, within a state, actions
//     increasing; then add_entry(y, p) for that row. Memory: exactly the final CSR arrays.
//   * from triplets: add(s, a, y, p) in any order; build() sorts them. Repeated (s, a, y)
//     entries are summed.
// Do not mix the two in one builder. build() validates (see TransitionKernel::from_csr): an
// error names the state, the action (with its label when the builder was given an ActionSpace)
// and the offending value.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "reach/core/types.h"
#include "reach/model/transition_kernel.h"

namespace reach {

class ActionSpace;

/// One transition probability Q(next | state, action) = probability.
struct Transition {
  Index state;
  ActionId action;
  Index next;
  Real probability;
};

class KernelBuilder {
 public:
  KernelBuilder(Index num_states, Index num_actions);
  /// Same, taking the action count and labels (for error messages) from `actions`.
  KernelBuilder(Index num_states, const ActionSpace& actions);

  /// Reserve room for `rows` rows and `nonzeros` entries (in-order mode).
  void reserve(Index rows, Index nonzeros);
  /// Starts the row of (state, action). Throws ModelError if out of order or out of range.
  void add_row(Index state, ActionId action);
  /// Adds Q(next | current row). Entries of one row may come in any column order.
  void add_entry(Index next, Real probability);
  /// Adds several entries to the current row at once (next[i], probability[i]).
  void add_entries(std::span<const StateId> next, std::span<const Real> probability);
  /// Appends many rows at once: row r is (state[r], action[r]) with the next length[r] entries
  /// of `next` and `probability`. The same checks and errors as add_row and add_entries row by
  /// row, in one pass; for rows of a few entries it costs a fraction of the calls.
  void add_rows(std::span<const Index> state, std::span<const ActionId> action,
                std::span<const Index> length, std::span<const StateId> next,
                std::span<const Real> probability);
  /// Triplet mode: adds Q(next | state, action) += probability.
  void add(Index state, ActionId action, Index next, Real probability);
  void add(const Transition& t) { add(t.state, t.action, t.next, t.probability); }

  /// Validates and returns the kernel; the builder is left empty.
  TransitionKernel build();

 private:
  std::string describe_action(ActionId a) const;
  void check_state(Index s, const char* what) const;
  void check_row(Index state, ActionId action) const;  // add_row's checks
  void push_row(Index state, ActionId action);
  Index state_of_row(Index row) const;
  void check_successors(std::span<const StateId> next) const;  // add_entries's
  TransitionKernel build_from_triplets();

  Index num_states_;
  Index num_actions_;
  std::vector<std::string> labels_;
  // in-order mode
  std::vector<Index> group_;  // group_[s + 1]: rows of state s (prefix sums at build())
  Index last_state_ = -1;     // the state of the last row
  std::vector<ActionId> row_action_;
  std::vector<Index> row_start_;
  std::vector<StateId> column_;
  std::vector<Real> value_;
  // triplet mode
  std::vector<Transition> triplets_;
};

}  // namespace reach
