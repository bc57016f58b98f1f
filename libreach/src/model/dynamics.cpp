// SPDX-License-Identifier: Apache-2.0
#include "reach/model/dynamics.h"

#include <utility>

#include "reach/core/error.h"

namespace reach {

AffineDynamics::AffineDynamics(Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::VectorXd c)
    : A_(std::move(A)), B_(std::move(B)), c_(std::move(c)) {
  REACH_THROW_UNLESS(A_.rows() == A_.cols() && A_.rows() > 0, ModelError,
                     "affine dynamics: A must be square, got " << A_.rows() << " x " << A_.cols());
  REACH_THROW_UNLESS(B_.rows() == A_.rows(), ModelError,
                     "affine dynamics: B has " << B_.rows() << " rows, expected " << A_.rows());
  REACH_THROW_UNLESS(c_.size() == A_.rows(), ModelError,
                     "affine dynamics: c has " << c_.size() << " entries, expected " << A_.rows());
  REACH_THROW_UNLESS(A_.allFinite() && B_.allFinite() && c_.allFinite(), ModelError,
                     "affine dynamics: entries must be finite");
}

void AffineDynamics::apply(const Real* x, const Real* u, Real* out) const {
  const Index d = A_.rows(), m = B_.cols();
  for (Index i = 0; i < d; ++i) {
    Real s = c_(i);
    for (Index j = 0; j < d; ++j)
      s += A_(i, j) * x[j];
    for (Index j = 0; j < m; ++j)
      s += B_(i, j) * u[j];
    out[i] = s;
  }
}

ExpressionDynamics::ExpressionDynamics(std::vector<std::string> components,
                                       std::vector<std::string> state_names,
                                       std::vector<std::string> input_names)
    : texts_(std::move(components)),
      state_names_(std::move(state_names)),
      input_names_(std::move(input_names)) {
  REACH_THROW_UNLESS(texts_.size() == state_names_.size(), ModelError,
                     "expression dynamics: " << texts_.size() << " components for "
                                             << state_names_.size() << " state axes");
  std::vector<std::string> vars = state_names_;
  vars.insert(vars.end(), input_names_.begin(), input_names_.end());
  for (const auto& t : texts_)
    components_.emplace_back(t, vars);
  scratch_.resize(vars.size());
}

void ExpressionDynamics::apply(const Real* x, const Real* u, Real* out) const {
  const std::size_t d = state_names_.size(), m = input_names_.size();
  for (std::size_t i = 0; i < d; ++i)
    scratch_[i] = x[i];
  for (std::size_t j = 0; j < m; ++j)
    scratch_[d + j] = u[j];
  for (std::size_t i = 0; i < d; ++i)
    out[i] = components_[i].evaluate(scratch_);
}

std::unique_ptr<Dynamics> ExpressionDynamics::clone() const {
  return std::make_unique<ExpressionDynamics>(texts_, state_names_, input_names_);
}

bool ExpressionDynamics::depends_on(Index component, Index axis) const {
  return components_[static_cast<std::size_t>(component)].uses(
      state_names_[static_cast<std::size_t>(axis)]);
}

}  // namespace reach
