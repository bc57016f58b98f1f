// SPDX-License-Identifier: Apache-2.0
// The kernel of a grid model whose noise is independent across axes, applied without storing
// the matrix (docs/performance.md, "Factored kernels").
//
// With separable noise the spatial part of every row is a product of per-axis factors,
//   P(y | x, u) = prod_i P_i(y_i | m_i),   m = f_q(x, u),
// the same cell-integrated factors (normal-CDF differences, boundaries applied) that
// build_grid_kernel multiplies out. The expectation H(x, a, V) = sum_y P(y | x, a) V(y) is
// contracted one axis at a time, axis 0 first:
//   T_0 = V,  T_{i+1}(x_S, y_{i+1..d-1}) = sum_{y_i} P_i(y_i | m_i(x_{D_i})) T_i(x_S', y_i, ...)
// where D_i are the state axes f_i depends on (Dynamics::depends_on) and S the union of
// D_0..D_i. Intermediate tensors are indexed by the source axes met so far, not by every state:
// for dynamics in which each axis moves on its own (x_i' = g_i(x_i, u) + w_i) every T_i has
// #cells entries and a sweep costs #cells * sum_i (band of P_i) per action, against
// #cells * prod_i (band of P_i) for the explicit matrix. Coupled dynamics cost more (at worst
// #cells^2 for the first axis) but never store a matrix.
//
// Mode switching multiplies in exactly: H((q, c), a) = sum_q' P_{q->q'}(x_c, u) E_q[V_q'](c).
// Nothing is truncated: every factor within the noise's support (9 sigma) is kept.
// The result does not depend on the thread count (each output is summed in one fixed order).
//
// It is a KernelOperator (model/kernel_operator.h): every action is enabled in every state
// (uniform row groups, row = state * #actions + action), `optimise` takes each action's
// expectation over all states and keeps the best, and `row` multiplies one row's factors out.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "reach/core/types.h"
#include "reach/model/grid_model.h"
#include "reach/model/transition_kernel.h"

namespace reach {

struct ContractionStep;

/// Size and cost of a factored kernel, computed from the model without building it.
struct FactoredEstimate {
  double table_bytes = 0;      ///< per-axis factor tables (and mode-switch weights)
  double workspace_bytes = 0;  ///< intermediate tensors of one expectation
  double multiply_adds = 0;    ///< per sweep (every action once)
  double bytes() const { return table_bytes + workspace_bytes; }
};

class FactoredKernel final : public KernelOperator {
 public:
  /// Why the model cannot be factored ("" if it can): noise that is not independent across
  /// axes (full covariance, discrete points).
  static std::string explain_unsupported(const GridModel& model);
  /// The size and cost of the kernel of `model` (which must be factorable).
  static FactoredEstimate estimate(const GridModel& model);

  /// Precomputes the per-axis factors. Throws ModelError if the model cannot be factored or the
  /// dynamics give a non-finite mean (naming the point and the action, as the sparse builder).
  explicit FactoredKernel(GridModel model);
  ~FactoredKernel();
  FactoredKernel(const FactoredKernel&) = delete;
  FactoredKernel& operator=(const FactoredKernel&) = delete;

  Index num_states() const override { return model_.num_states(); }
  Index num_actions() const override { return model_.actions.size(); }
  const GridModel& model() const { return model_; }
  /// Bytes of the factor tables held.
  double table_bytes() const;
  /// Multiply-adds of one sweep (every action once).
  double multiply_adds_per_sweep() const;
  /// Entries of the rows row() multiplies out (products of factor lengths, times the modes a
  /// row switches to): all rows up to 2^16, else a seeded sample scaled up with a 10% margin.
  double computed_row_nonzeros() const;
  /// Mass the rows lose (across absorbing boundaries), as TransitionKernel::deficit() of the
  /// equivalent matrix: a row's sum is the product of its per-axis factor sums. Rows are
  /// numbered state * num_actions() + action (every action is enabled everywhere).
  const KernelDeficit& deficit() const override { return deficit_; }

  /// out[x] = sum_y Q(y | x, a) v(y) for every state x (v and out have num_states() entries).
  /// `work` from make_workspace(); `threads` as SolverSettings::threads; the result is the same
  /// for any thread count.
  void expectation(ActionId a, const Real* v, Real* out, OperatorWorkspace* work,
                   int threads) const;

  // KernelOperator
  std::string storage() const override { return "factored"; }
  RowGroups row_groups() const override { return RowGroups::uniform(num_states(), num_actions()); }
  double stored_bytes() const override { return table_bytes(); }
  std::string summary() const override;
  std::unique_ptr<OperatorWorkspace> make_workspace() const override;
  void optimise(StateBlock block, Direction direction, const Real* v, Real* best, ActionId* arg,
                OperatorWorkspace* work, int threads) const override;
  void evaluate(StateBlock block, const ActionId* actions, const Real* v, Real* out,
                OperatorWorkspace* work, int threads) const override;
  RowView row(Index r, RowBuffer& buffer) const override;
  double materialized_bytes() const override;
  /// build_grid_kernel on the model (with its truncation), after the memory check.
  std::shared_ptr<const TransitionKernel> materialize(double memory_limit_bytes = 0) const override;

  /// The same kernel as an explicit matrix: build_grid_kernel on the model, with its build
  /// report (no memory check: materialize() checks).
  GridKernel build_matrix() const;

 private:
  struct ModeTables;
  class Workspace;
  void spatial(const ModeTables& t, ActionId a, const Real* v, Real* out, Workspace& work,
               int threads) const;
  /// Axis i's factor row (its table row index) for cell multi-index `idx` in mode table t.
  Index factor_row(const ModeTables& t, Index i, const Index* idx) const;
  // The constructor's parts: one axis's factor tables, the mean of one of its rows, and the
  // mode-switch weights of mode q.
  void build_level(ModeTables& t, const ModeModel& mm, Index i);
  // Axis i's factor table for action a; the last three are the calling thread's scratch.
  void build_table(ModeTables& t, const ModeModel& mm, Index i, ActionId a, const Dynamics& f,
                   std::vector<Real>& x, std::vector<Real>& mean,
                   std::vector<std::pair<Index, Real>>& entries) const;
  Real factor_mean(const ModeModel& mm, const ContractionStep& L, Index i, Index r, ActionId a,
                   const Dynamics& f, const Eigen::VectorXd& u, std::vector<Real>& x,
                   std::vector<Real>& mean) const;
  void build_switch_weights(ModeTables& t, Index q);

  void compute_deficit();

  GridModel model_;
  std::vector<std::unique_ptr<ModeTables>> modes_;
  KernelDeficit deficit_;
};

}  // namespace reach
