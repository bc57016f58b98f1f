// SPDX-License-Identifier: Apache-2.0
#include "reach/model/dynamics.h"

#include <cmath>
#include <limits>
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

bool AffineDynamics::bounds(const Real* lo, const Real* hi, const Real* u, Real* out_lo,
                            Real* out_hi) const {
  // Each of the n = d + m + 1 terms has its exact range at an end of its variable; summing n
  // floating-point numbers errs by at most (n - 1) u sum|t| and each product by u |t|, so
  // 2 (n + 2) u sum|t| (the sum of magnitudes itself rounded) plus the smallest normal number
  // (for underflow) covers the error (Higham, Accuracy and Stability, sec. 3.1).
  constexpr Real u_round = std::numeric_limits<Real>::epsilon() / 2;
  const Index d = A_.rows(), m = B_.cols();
  const Real n = static_cast<Real>(d + m + 1);
  for (Index i = 0; i < d; ++i) {
    Real low = c_(i), high = c_(i), magnitude = std::abs(c_(i));
    for (Index j = 0; j < d; ++j) {
      const Real a = A_(i, j) * lo[j], b = A_(i, j) * hi[j];
      low += std::min(a, b);
      high += std::max(a, b);
      magnitude += std::max(std::abs(a), std::abs(b));
    }
    for (Index j = 0; j < m; ++j) {
      const Real t = B_(i, j) * u[j];
      low += t;
      high += t;
      magnitude += std::abs(t);
    }
    const Real margin = 2 * (n + 2) * u_round * magnitude + std::numeric_limits<Real>::min();
    out_lo[i] = low - margin;
    out_hi[i] = high + margin;
  }
  return true;
}

ExpressionDynamics::ExpressionDynamics(std::vector<std::string> components,
                                       std::vector<std::string> state_names,
                                       std::vector<std::string> input_names,
                                       std::vector<Real> lipschitz)
    : texts_(std::move(components)),
      state_names_(std::move(state_names)),
      input_names_(std::move(input_names)),
      lipschitz_(std::move(lipschitz)) {
  REACH_THROW_UNLESS(texts_.size() == state_names_.size(), ModelError,
                     "expression dynamics: " << texts_.size() << " components for "
                                             << state_names_.size() << " state axes");
  REACH_THROW_UNLESS(lipschitz_.empty() || lipschitz_.size() == texts_.size(), ModelError,
                     "expression dynamics: " << lipschitz_.size() << " Lipschitz constants for "
                                             << texts_.size() << " components");
  for (Real L : lipschitz_)
    REACH_THROW_UNLESS(
        std::isfinite(L) && L >= 0, ModelError,
        "expression dynamics: a Lipschitz constant must be finite and >= 0, got " << L);
  std::vector<std::string> vars = state_names_;
  vars.insert(vars.end(), input_names_.begin(), input_names_.end());
  for (const auto& t : texts_)
    components_.emplace_back(t, vars);
  scratch_.resize(vars.size());
  scratch_hi_.resize(vars.size());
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
  return std::make_unique<ExpressionDynamics>(texts_, state_names_, input_names_, lipschitz_);
}

bool ExpressionDynamics::bounds(const Real* lo, const Real* hi, const Real* u, Real* out_lo,
                                Real* out_hi) const {
  const std::size_t d = state_names_.size(), m = input_names_.size();
  constexpr Real inf = std::numeric_limits<Real>::infinity();
  Real radius = 0;  // the half-diagonal from the rounded center, rounded up
  for (std::size_t i = 0; i < d; ++i) {
    if (lipschitz_.empty()) {
      scratch_[i] = lo[i];
      scratch_hi_[i] = hi[i];
    } else {
      const Real c = lo[i] + (hi[i] - lo[i]) / 2;
      const Real half = std::nextafter(std::max(c - lo[i], hi[i] - c), inf);
      radius = std::nextafter(radius + half * half, inf);
      scratch_[i] = scratch_hi_[i] = c;
    }
  }
  radius = std::nextafter(std::sqrt(radius), inf);
  for (std::size_t j = 0; j < m; ++j)
    scratch_[d + j] = scratch_hi_[d + j] = u[j];
  for (std::size_t i = 0; i < d; ++i) {
    auto [a, b] = components_[i].bounds(scratch_, scratch_hi_);
    if (!lipschitz_.empty()) {
      const Real spread = std::nextafter(lipschitz_[i] * radius, inf);
      a = std::nextafter(a - spread, -inf);
      b = std::nextafter(b + spread, inf);
    }
    out_lo[i] = a;
    out_hi[i] = b;
  }
  return true;
}

bool ExpressionDynamics::depends_on(Index component, Index axis) const {
  return components_[static_cast<std::size_t>(component)].uses(
      state_names_[static_cast<std::size_t>(axis)]);
}

}  // namespace reach
