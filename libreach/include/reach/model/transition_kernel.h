// SPDX-License-Identifier: Apache-2.0
// A controlled transition kernel Q(y | x, a) on a finite state space, stored once in flat CSR
// arrays with row groups (the layout of Storm's SparseMatrix and PRISM's explicit engine):
//
//   state s owns rows  [row_group_start[s], row_group_start[s+1])   one row per enabled action
//   row r is action    row_action[r]                                 increasing within a group
//   row r has entries  [row_start[r], row_start[r+1]) of (column, value)  sorted by column
//
// Shapes: row_group_start #states+1, row_action #rows, row_start #rows+1, column/value #nonzeros.
// Rows may be sub-stochastic: 1 - sum_y Q(y|x,a) is the probability of leaving the modelled
// domain, which every objective counts as failure (outside every safe set). The kernel records
// the largest and total deficit. Construct through KernelBuilder or TransitionKernel::from_csr,
// both of which validate (docs/data-layout.md).
//
// The arrays are owned (from_csr takes vectors) or borrowed (from_csr_view: a caller's arrays,
// e.g. NumPy buffers, kept alive by a handle the kernel holds), read through one span either way.
//
// It is a KernelOperator (model/kernel_operator.h) that stores its rows: `stage` is the fused
// sweep (every row's expectation, the optimum, its action and V_k in one pass over each row
// group), bit for bit the values of the reference form (stage_by_optimise over `optimise`).
#pragma once

#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "reach/core/types.h"
#include "reach/model/kernel_operator.h"

namespace reach {

namespace detail {

/// The sum of term(e) over the entries [begin, end) of one row, in the order every row sum of
/// the kernel uses. Rows of 16 or more entries are added in four interleaved partial sums,
/// combined as (s0 + s1) + (s2 + s3), then the remaining entries in order: one chain of additions
/// would cost an addition's latency per entry (BAS-4D, 3089 entries a row: its solve 1.3-1.6x
/// faster, docs/performance.md). Shorter rows are added in order.
template <class Term>
[[gnu::always_inline]] inline Real sum_over_row(Index begin, Index end, Term term) {
  Real sum = 0;
  Index e = begin;
  if (end - begin >= 16) {
    Real lane[4] = {0, 0, 0, 0};
    for (; e + 4 <= end; e += 4)
      for (int j = 0; j < 4; ++j)
        lane[j] += term(e + j);
    sum = (lane[0] + lane[1]) + (lane[2] + lane[3]);
  }
  for (; e < end; ++e)
    sum += term(e);
  return sum;
}

/// A row's expectation sum val[e] v[col[e]]: the one definition, shared by
/// TransitionKernel::expectation and the fused sweep so that they agree bit for bit.
[[gnu::always_inline]] inline Real row_dot(const Real* val, const StateId* col, Index begin,
                                           Index end, const Real* v) {
  return sum_over_row(begin, end, [&](Index e) { return val[e] * v[col[e]]; });
}

}  // namespace detail

/// The sum of a row's values, added as every row sum of a kernel is (detail::sum_over_row): for
/// a TransitionKernel's row r, the same number as its row_sum(r).
inline Real row_sum(const RowView& row) {
  const Real* v = row.values.data();
  return detail::sum_over_row(0, static_cast<Index>(row.values.size()),
                              [v](Index e) { return v[e]; });
}

namespace detail {

/// An array a kernel owns or borrows; reads go through one span in both cases.
template <class T>
class KernelArray {
 public:
  KernelArray() = default;
  explicit KernelArray(std::vector<T> owned) : owned_(std::move(owned)), view_(owned_) {}
  explicit KernelArray(std::span<const T> borrowed) : view_(borrowed), borrowed_(true) {}
  KernelArray(const KernelArray& o)
      : owned_(o.owned_),
        view_(o.borrowed_ ? o.view_ : std::span<const T>(owned_)),
        borrowed_(o.borrowed_) {}
  KernelArray(KernelArray&& o) noexcept
      : owned_(std::move(o.owned_)),
        view_(o.borrowed_ ? o.view_ : std::span<const T>(owned_)),
        borrowed_(o.borrowed_) {}
  KernelArray& operator=(KernelArray o) noexcept {
    owned_.swap(o.owned_);
    borrowed_ = o.borrowed_;
    view_ = borrowed_ ? o.view_ : std::span<const T>(owned_);
    return *this;
  }

  const T& operator[](std::size_t i) const { return view_[i]; }
  std::size_t size() const { return view_.size(); }
  const T& front() const { return view_.front(); }
  const T& back() const { return view_.back(); }
  std::span<const T> span() const { return view_; }
  bool borrowed() const { return borrowed_; }

 private:
  std::vector<T> owned_;
  std::span<const T> view_;
  bool borrowed_ = false;
};

}  // namespace detail

class TransitionKernel final : public KernelOperator,
                               public std::enable_shared_from_this<TransitionKernel> {
 public:
  /// Validates and takes the arrays: sizes consistent, groups non-empty with increasing action
  /// ids < num_actions, columns < num_states sorted without repeats within a row, values finite
  /// and >= 0, row sums <= 1 + kRowSumTolerance. Throws ModelError naming state, action, value.
  static TransitionKernel from_csr(Index num_states, Index num_actions,
                                   std::vector<Index> row_group_start,
                                   std::vector<ActionId> row_action, std::vector<Index> row_start,
                                   std::vector<StateId> column, std::vector<Real> value);
  /// The same checks on a caller's arrays, without copying them: the kernel reads them in place
  /// and holds `keep_alive` (which must own them) for as long as it lives. The caller must not
  /// change them afterwards (the bindings make them read-only).
  static TransitionKernel from_csr_view(Index num_states, Index num_actions,
                                        std::span<const Index> row_group_start,
                                        std::span<const ActionId> row_action,
                                        std::span<const Index> row_start,
                                        std::span<const StateId> column,
                                        std::span<const Real> value,
                                        std::shared_ptr<const void> keep_alive);

  Index num_states() const override { return num_states_; }
  Index num_actions() const override { return num_actions_; }
  Index num_rows() const { return static_cast<Index>(row_action_.size()); }
  Index num_nonzeros() const { return static_cast<Index>(value_.size()); }
  /// Bytes held by the CSR arrays (owned or borrowed).
  Index memory_bytes() const;
  /// True if the column and value arrays are borrowed (from_csr_view).
  bool borrows_arrays() const { return value_.borrowed(); }

  Index group_begin(Index s) const { return row_group_start_[static_cast<std::size_t>(s)]; }
  Index group_end(Index s) const { return row_group_start_[static_cast<std::size_t>(s) + 1]; }
  ActionId row_action(Index r) const { return row_action_[static_cast<std::size_t>(r)]; }
  Index row_begin(Index r) const { return row_start_[static_cast<std::size_t>(r)]; }
  Index row_end(Index r) const { return row_start_[static_cast<std::size_t>(r) + 1]; }
  /// Row of state s for action a, or -1 if a is not enabled in s.
  Index find_row(Index s, ActionId a) const;

  /// Expected value sum_y Q(y | row) v(y) of row r (the operator H of paper eq. (2)).
  /// Rows of 16 or more entries are summed in four lanes (detail::row_dot).
  Real expectation(Index r, const Real* v) const {
    return detail::row_dot(value_.span().data(), column_.span().data(), row_begin(r), row_end(r),
                           v);
  }
  /// Sum of row r's entries, added as every row sum is (detail::sum_over_row): the same number
  /// as expectation(r, v) for v = 1.
  Real row_sum(Index r) const;

  std::span<const Index> row_group_start() const { return row_group_start_.span(); }
  std::span<const ActionId> row_actions() const { return row_action_.span(); }
  std::span<const Index> row_start() const { return row_start_.span(); }
  std::span<const StateId> columns() const { return column_.span(); }
  std::span<const Real> values() const { return value_.span(); }
  const KernelDeficit& deficit() const override { return deficit_; }
  // KernelOperator
  std::string storage() const override { return "sparse"; }
  RowGroups row_groups() const override {
    return RowGroups::explicit_groups(row_group_start_.span(), row_action_.span());
  }
  double stored_bytes() const override { return static_cast<double>(memory_bytes()); }
  std::string summary() const override;
  void optimise(StateBlock block, Direction direction, const Real* v, Real* best, ActionId* arg,
                OperatorWorkspace* work, int threads) const override;
  void evaluate(StateBlock block, const ActionId* actions, const Real* v, Real* out,
                OperatorWorkspace* work, int threads) const override;
  void stage(const StageCoefficients& c, Direction direction, const Real* next, Real* out,
             ActionId* policy, OperatorWorkspace* work, int threads, std::span<Real> scratch_best,
             std::span<ActionId> scratch_arg, ClampStats& clamps) const override;
  RowView row(Index r, RowBuffer&) const override {
    const auto b = static_cast<std::size_t>(row_begin(r));
    const auto n = static_cast<std::size_t>(row_end(r) - row_begin(r));
    return {column_.span().subspan(b, n), value_.span().subspan(b, n)};
  }
  const TransitionKernel* explicit_rows() const override { return this; }
  double materialized_bytes() const override { return stored_bytes(); }
  /// This kernel itself (shared with its owner), or a copy if no shared_ptr owns it.
  std::shared_ptr<const TransitionKernel> materialize(double memory_limit_bytes = 0) const override;

  /// L if every row has exactly L >= 1 entries (so row r starts at entry L * r), else 0. The
  /// sweep uses it to skip the row offsets and unroll the entry loop (docs/performance.md).
  Index uniform_row_length() const { return uniform_row_length_; }

 private:
  TransitionKernel() = default;
  /// Checks the arrays set in `k` and records the deficit (ModelError on the first violation).
  static void validate(TransitionKernel& k);

  Index num_states_ = 0;
  Index num_actions_ = 0;
  detail::KernelArray<Index> row_group_start_;
  detail::KernelArray<ActionId> row_action_;
  detail::KernelArray<Index> row_start_;
  detail::KernelArray<StateId> column_;
  detail::KernelArray<Real> value_;
  std::shared_ptr<const void> keep_alive_;  ///< owner of borrowed arrays
  KernelDeficit deficit_;
  Index uniform_row_length_ = 0;
};

}  // namespace reach
