// SPDX-License-Identifier: Apache-2.0
#include "reach/model/kernel_builder.h"

#include <sys/mman.h>

#include <cstdint>

#include <algorithm>
#include <exception>
#include <numeric>
#include <utility>

#include "reach/core/error.h"
#include "reach/model/action_space.h"

namespace reach {

KernelBuilder::KernelBuilder(Index num_states, Index num_actions)
    : num_states_(num_states), num_actions_(num_actions) {
  REACH_THROW_UNLESS(
      num_states >= 1 && num_states <= kMaxStates, ModelError,
      "kernel builder: number of states must be in [1, " << kMaxStates << "], got " << num_states);
  REACH_THROW_UNLESS(num_actions >= 1, ModelError,
                     "kernel builder: number of actions must be >= 1, got " << num_actions);
  row_start_.push_back(0);
}

KernelBuilder::KernelBuilder(Index num_states, const ActionSpace& actions)
    : KernelBuilder(num_states, actions.size()) {
  labels_ = actions.labels();
}

std::string KernelBuilder::describe_action(ActionId a) const {
  std::string s = std::to_string(a);
  if (a < labels_.size()) s += " ('" + labels_[a] + "')";
  return s;
}

void KernelBuilder::check_state(Index s, const char* what) const {
  REACH_THROW_UNLESS(
      s >= 0 && s < num_states_, ModelError,
      "kernel builder: " << what << " " << s << " out of range [0, " << num_states_ << ")");
}

namespace {

// Asks the kernel for transparent huge pages on a large reserved array before it is first
// touched: filling a 10^8-nonzero kernel otherwise takes 3e5 page faults, measured as half of
// the BAS-4D build on the project machine (docs/performance.md). A hint only.
template <class T>
void advise_huge_pages(const std::vector<T>& v) {
#ifdef MADV_HUGEPAGE
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const auto begin = reinterpret_cast<std::uintptr_t>(v.data());
  const std::uintptr_t end = begin + v.capacity() * sizeof(T);
  const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
  if (end > first + kHuge)
    madvise(reinterpret_cast<void*>(first), (end - first) & ~(kHuge - 1), MADV_HUGEPAGE);
#else
  (void)v;
#endif
}

}  // namespace

void KernelBuilder::reserve(Index rows, Index nonzeros) {
  row_action_.reserve(static_cast<std::size_t>(rows));
  row_start_.reserve(static_cast<std::size_t>(rows) + 1);
  column_.reserve(static_cast<std::size_t>(nonzeros));
  value_.reserve(static_cast<std::size_t>(nonzeros));
  advise_huge_pages(column_);
  advise_huge_pages(value_);
}

void KernelBuilder::push_row(Index state, ActionId action) {
  // Rows per state, counted in a per-state array (not a state per row: 8 bytes a row less to
  // hold and to write, a quarter of a camera kernel's row arrays).
  if (group_.empty()) group_.assign(static_cast<std::size_t>(num_states_) + 1, 0);
  row_action_.push_back(action);  // the only step that can throw, first
  ++group_[static_cast<std::size_t>(state) + 1];
  last_state_ = state;
}

Index KernelBuilder::state_of_row(Index row) const {
  // (For error messages only: a walk over the per-state counts.)
  Index rows = 0;
  for (Index s = 0; s < num_states_; ++s) {
    rows += group_[static_cast<std::size_t>(s) + 1];
    if (rows > row) return s;
  }
  return num_states_;
}

void KernelBuilder::add_row(Index state, ActionId action) {
  check_row(state, action);
  push_row(state, action);
  row_start_.push_back(static_cast<Index>(value_.size()));
}

void KernelBuilder::check_row(Index state, ActionId action) const {
  REACH_THROW_UNLESS(triplets_.empty(), ModelError,
                     "kernel builder: add_row cannot be mixed with triplet add()");
  check_state(state, "state");
  REACH_THROW_UNLESS(static_cast<Index>(action) < num_actions_, ModelError,
                     "kernel builder: state " << state << ": action id " << action
                                              << " out of range [0, " << num_actions_ << ")");
  if (!row_action_.empty()) {
    Index prev = last_state_;
    REACH_THROW_UNLESS(state > prev || (state == prev && action > row_action_.back()), ModelError,
                       "kernel builder: row (state "
                           << state << ", action " << describe_action(action)
                           << ") comes after (state " << prev << ", action " << row_action_.back()
                           << "); rows must be in increasing order");
  }
}

void KernelBuilder::add_entry(Index next, Real probability) {
  REACH_THROW_UNLESS(!row_action_.empty(), ModelError,
                     "kernel builder: add_entry before any add_row");
  REACH_THROW_UNLESS(next >= 0 && next < num_states_, ModelError,
                     "kernel builder: state "
                         << last_state_ << ", action " << describe_action(row_action_.back())
                         << ": successor " << next << " out of range [0, " << num_states_ << ")");
  column_.push_back(static_cast<StateId>(next));
  value_.push_back(probability);
  row_start_.back() = static_cast<Index>(value_.size());
}

void KernelBuilder::add_entries(std::span<const StateId> next, std::span<const Real> probability) {
  REACH_THROW_UNLESS(!row_action_.empty(), ModelError,
                     "kernel builder: add_entries before any add_row");
  REACH_THROW_UNLESS(next.size() == probability.size(), ModelError,
                     "kernel builder: " << next.size() << " successors for " << probability.size()
                                        << " probabilities");
  check_successors(next);
  column_.insert(column_.end(), next.begin(), next.end());
  value_.insert(value_.end(), probability.begin(), probability.end());
  row_start_.back() = static_cast<Index>(value_.size());
}

void KernelBuilder::add_rows(std::span<const Index> state, std::span<const ActionId> action,
                             std::span<const Index> length, std::span<const StateId> next,
                             std::span<const Real> probability) {
  REACH_THROW_UNLESS(state.size() == action.size() && state.size() == length.size(), ModelError,
                     "kernel builder: " << state.size() << " states, " << action.size()
                                        << " actions and " << length.size()
                                        << " lengths for one run of rows");
  REACH_THROW_UNLESS(next.size() == probability.size(), ModelError,
                     "kernel builder: " << next.size() << " successors for " << probability.size()
                                        << " probabilities");
  std::size_t total = 0;
  for (Index len : length) {
    REACH_THROW_UNLESS(len >= 0, ModelError, "kernel builder: a row of length " << len);
    total += static_cast<std::size_t>(len);
  }
  REACH_THROW_UNLESS(
      total == next.size(), ModelError,
      "kernel builder: rows of " << total << " entries in all, given " << next.size());
  // Row by row only for the checks; the entries are appended in one copy. After an error the
  // builder is as before the call.
  const std::size_t rows_before = row_action_.size();
  const Index last_before = last_state_;
  try {
    std::size_t e = 0;
    for (std::size_t r = 0; r < state.size(); ++r) {
      check_row(state[r], action[r]);
      push_row(state[r], action[r]);
      const auto len = static_cast<std::size_t>(length[r]);
      check_successors(next.subspan(e, len));
      e += len;
      row_start_.push_back(static_cast<Index>(value_.size() + e));
    }
    column_.insert(column_.end(), next.begin(), next.end());
    value_.insert(value_.end(), probability.begin(), probability.end());
  } catch (...) {
    for (std::size_t r = 0; r < row_action_.size() - rows_before; ++r)
      --group_[static_cast<std::size_t>(state[r]) + 1];
    last_state_ = last_before;
    row_action_.resize(rows_before);
    row_start_.resize(rows_before + 1);
    column_.resize(static_cast<std::size_t>(row_start_.back()));
    value_.resize(column_.size());
    throw;
  }
}

void KernelBuilder::check_successors(std::span<const StateId> next) const {
  // The largest successor first (a loop the compiler vectorises), the culprit only if it fails.
  StateId largest = 0;
  for (StateId y : next)
    largest = std::max(largest, y);
  if (static_cast<Index>(largest) >= num_states_)
    for (StateId y : next)
      REACH_THROW_UNLESS(static_cast<Index>(y) < num_states_, ModelError,
                         "kernel builder: state "
                             << last_state_ << ", action " << describe_action(row_action_.back())
                             << ": successor " << y << " out of range [0, " << num_states_ << ")");
}

void KernelBuilder::add(Index state, ActionId action, Index next, Real probability) {
  REACH_THROW_UNLESS(row_action_.empty(), ModelError,
                     "kernel builder: triplet add() cannot be mixed with add_row");
  check_state(state, "state");
  check_state(next, "successor");
  REACH_THROW_UNLESS(static_cast<Index>(action) < num_actions_, ModelError,
                     "kernel builder: state " << state << ": action id " << action
                                              << " out of range [0, " << num_actions_ << ")");
  triplets_.push_back({state, action, next, probability});
}

TransitionKernel KernelBuilder::build_from_triplets() {
  std::sort(triplets_.begin(), triplets_.end(), [](const Transition& a, const Transition& b) {
    if (a.state != b.state) return a.state < b.state;
    if (a.action != b.action) return a.action < b.action;
    return a.next < b.next;
  });
  for (std::size_t i = 0; i < triplets_.size();) {
    const Transition& t = triplets_[i];
    if (row_action_.empty() || last_state_ != t.state || row_action_.back() != t.action) {
      push_row(t.state, t.action);
      row_start_.push_back(static_cast<Index>(value_.size()));
    }
    Real p = 0;
    std::size_t j = i;
    for (; j < triplets_.size() && triplets_[j].state == t.state &&
           triplets_[j].action == t.action && triplets_[j].next == t.next;
         ++j)
      p += triplets_[j].probability;
    column_.push_back(static_cast<StateId>(t.next));
    value_.push_back(p);
    row_start_.back() = static_cast<Index>(value_.size());
    i = j;
  }
  triplets_.clear();
  triplets_.shrink_to_fit();
  return build();
}

TransitionKernel KernelBuilder::build() {
  if (!triplets_.empty()) return build_from_triplets();
  // Sort each row by column (in-order mode allows any column order within a row) and reject
  // repeats with a message that names the row. Rows are independent, so this runs on every
  // thread; the error is that of the first row with a repeat, as in one pass in row order.
  const auto rows = static_cast<Index>(row_start_.size()) - 1;
  Index first_repeat = rows;
  std::exception_ptr failure;
#ifdef REACH_HAVE_OPENMP
#pragma omp parallel if (value_.size() > (std::size_t{1} << 20))
#endif
  {
    std::vector<std::pair<StateId, Real>> scratch;
#ifdef REACH_HAVE_OPENMP
#pragma omp for schedule(dynamic, 64) reduction(min : first_repeat)
#endif
    for (Index r = 0; r < rows; ++r) {
      const auto b = static_cast<std::size_t>(row_start_[static_cast<std::size_t>(r)]);
      const auto e = static_cast<std::size_t>(row_start_[static_cast<std::size_t>(r) + 1]);
      const StateId* c = column_.data();
      bool increasing = true;  // the usual case, checked in one branch-free pass
      for (std::size_t i = b + 1; i < e; ++i)
        increasing &= c[i] > c[i - 1];
      if (increasing) continue;
      try {  // nothing may leave an OpenMP region; only the allocation can throw
        scratch.clear();
        for (std::size_t i = b; i < e; ++i)
          scratch.emplace_back(column_[i], value_[i]);
      } catch (...) {
#ifdef REACH_HAVE_OPENMP
#pragma omp critical(reach_kernel_builder_error)
#endif
        if (!failure) failure = std::current_exception();
        continue;
      }
      std::sort(scratch.begin(), scratch.end());
      for (std::size_t i = b; i < e; ++i)
        std::tie(column_[i], value_[i]) = scratch[i - b];
      for (std::size_t i = b + 1; i < e; ++i)
        if (column_[i] == column_[i - 1]) first_repeat = std::min(first_repeat, r);
    }
  }
  if (failure) std::rethrow_exception(failure);
  if (first_repeat < rows) {
    const auto r = static_cast<std::size_t>(first_repeat);
    for (auto i = static_cast<std::size_t>(row_start_[r]) + 1;
         i < static_cast<std::size_t>(row_start_[r + 1]); ++i)
      REACH_THROW_UNLESS(column_[i] != column_[i - 1], ModelError,
                         "kernel builder: state " << state_of_row(static_cast<Index>(r))
                                                  << ", action " << describe_action(row_action_[r])
                                                  << ": successor " << column_[i]
                                                  << " given twice");
  }
  // Row groups from the rows per state; states without rows are reported by from_csr.
  std::vector<Index> group = std::move(group_);
  group.resize(static_cast<std::size_t>(num_states_) + 1, 0);
  std::partial_sum(group.begin(), group.end(), group.begin());
  try {
    return TransitionKernel::from_csr(num_states_, num_actions_, std::move(group),
                                      std::move(row_action_), std::move(row_start_),
                                      std::move(column_), std::move(value_));
  } catch (const ModelError& e) {
    if (labels_.empty()) throw;
    // from_csr knows only action ids; add the label table so the message can be read.
    std::string msg = e.what();
    msg += " (actions:";
    for (std::size_t a = 0; a < labels_.size(); ++a)
      msg += " " + std::to_string(a) + "='" + labels_[a] + "'";
    msg += ")";
    throw ModelError(msg);
  }
}

}  // namespace reach
