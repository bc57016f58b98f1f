// SPDX-License-Identifier: Apache-2.0
// The deterministic part f(x, u) of x' = f(x, u) + w, one map per discrete mode.
//
//   AffineDynamics       f(x, u) = A x + B u + c     (A: d x d, B: d x m, c: d)
//   ExpressionDynamics   f_i(x, u) given as expressions over the state axis and input names
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "reach/core/types.h"
#include "reach/expr/expression.h"

namespace reach {

class Dynamics {
 public:
  virtual ~Dynamics() = default;
  /// out = f(x, u); x has state_dimension() entries, u input_dimension(), out state_dimension().
  virtual void apply(const Real* x, const Real* u, Real* out) const = 0;
  virtual Index state_dimension() const = 0;
  virtual Index input_dimension() const = 0;
  /// An independent copy safe to use from another thread.
  virtual std::unique_ptr<Dynamics> clone() const = 0;
  /// False only if f_component(x, u) is known not to vary with x_axis. The factored kernel
  /// (factored_kernel.h) contracts over fewer source axes where it is false; the default (true)
  /// is always correct.
  virtual bool depends_on(Index /*component*/, Index /*axis*/) const { return true; }
  /// Bounds of f over the box lo <= x <= hi (state_dimension() entries each) for the input u:
  /// out_lo[i] <= f_i(x, u) <= out_hi[i] for every x in the box, rounding included. The interval
  /// abstraction (docs/bounds.md) needs them; it refuses dynamics whose bounds() returns false,
  /// as the default does. A plugin's dynamics override it to take part in bounds solves.
  virtual bool bounds(const Real* lo, const Real* hi, const Real* u, Real* out_lo,
                      Real* out_hi) const {
    (void)lo, (void)hi, (void)u, (void)out_lo, (void)out_hi;
    return false;
  }
};

class AffineDynamics final : public Dynamics {
 public:
  /// Throws ModelError on inconsistent shapes or non-finite entries.
  AffineDynamics(Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::VectorXd c);
  void apply(const Real* x, const Real* u, Real* out) const override;
  Index state_dimension() const override { return A_.rows(); }
  Index input_dimension() const override { return B_.cols(); }
  std::unique_ptr<Dynamics> clone() const override {
    return std::make_unique<AffineDynamics>(A_, B_, c_);
  }
  bool depends_on(Index component, Index axis) const override { return A_(component, axis) != 0; }
  /// Exact over the box up to rounding: each term's range from its ends, widened by an a-priori
  /// bound on the floating-point error of the sum.
  bool bounds(const Real* lo, const Real* hi, const Real* u, Real* out_lo,
              Real* out_hi) const override;

 private:
  Eigen::MatrixXd A_, B_;
  Eigen::VectorXd c_;
};

class ExpressionDynamics final : public Dynamics {
 public:
  /// `components[i]` is f_i over the variables state_names then input_names. `lipschitz`, if
  /// not empty, declares one constant per component: |f_i(x, u) - f_i(y, u)| <= L_i |x - y|_2,
  /// which bounds() then uses instead of interval arithmetic (ModelError if the sizes differ or
  /// a constant is negative or not finite).
  ExpressionDynamics(std::vector<std::string> components, std::vector<std::string> state_names,
                     std::vector<std::string> input_names, std::vector<Real> lipschitz = {});
  void apply(const Real* x, const Real* u, Real* out) const override;
  Index state_dimension() const override { return static_cast<Index>(state_names_.size()); }
  Index input_dimension() const override { return static_cast<Index>(input_names_.size()); }
  std::unique_ptr<Dynamics> clone() const override;
  /// True if the expression of f_component names the axis.
  bool depends_on(Index component, Index axis) const override;
  /// Interval arithmetic over each expression (Expression::bounds), or, with declared Lipschitz
  /// constants, f_i(center) (enclosed by interval arithmetic at the point) widened by L_i times
  /// the cell's half-diagonal. Throws UnsupportedError for an expression with no interval form
  /// over the box (Expression::bounds).
  bool bounds(const Real* lo, const Real* hi, const Real* u, Real* out_lo,
              Real* out_hi) const override;
  const std::vector<Real>& lipschitz() const { return lipschitz_; }

 private:
  std::vector<std::string> texts_, state_names_, input_names_;
  std::vector<Real> lipschitz_;
  std::vector<Expression> components_;
  mutable std::vector<Real> scratch_, scratch_hi_;
};

}  // namespace reach
