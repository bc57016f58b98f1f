// SPDX-License-Identifier: Apache-2.0
// Additive noise w in x' = f(x, u) + w, and the probability that x' lands in a grid cell.
//
//   GaussianNoise            independent N(0, sigma_i^2) per axis (sigma_i = 0: no noise on i)
//   CorrelatedGaussianNoise  N(0, Sigma), Sigma symmetric positive definite
//   UniformNoise             uniform on the box [lo, hi] (lo_i = hi_i: no noise on i)
//   DiscreteNoise            w = points[j] with probability probabilities[j]
//   ProductNoise             any distribution independent across axes, given by its per-axis
//                            interval probabilities (how plugins add noise types)
//
// Shapes: vectors have one entry per state axis; DiscreteNoise::points is #points x #axes.
#pragma once

#include <memory>
#include <optional>
#include <random>
#include <utility>
#include <variant>

#include <Eigen/Core>

#include "reach/core/types.h"

namespace reach {

struct GaussianNoise {
  Eigen::VectorXd sigma;  ///< standard deviations (not variances)
};

struct CorrelatedGaussianNoise {
  Eigen::MatrixXd covariance;
  Eigen::MatrixXd cholesky;  ///< lower-triangular L with L L^T = covariance (filled by make)
  /// Checks symmetry and positive definiteness; throws ModelError naming the problem.
  static CorrelatedGaussianNoise make(Eigen::MatrixXd covariance);
};

struct UniformNoise {
  Eigen::VectorXd lo, hi;
};

struct DiscreteNoise {
  Eigen::MatrixXd points;
  Eigen::VectorXd probabilities;
};

/// A noise independent across axes, w_i ~ F_i, defined by its interval probabilities. Plugins
/// derive from it to add distributions; the kernel builder integrates it exactly over cells.
/// The builders call its const methods from several threads at once: they must not write state.
class ProductNoise {
 public:
  virtual ~ProductNoise() = default;
  /// Number of axes.
  virtual Index dimension() const = 0;
  /// P(lo <= m + w_axis < hi); must be a probability, monotone in the interval.
  virtual Real interval_probability(Index axis, Real m, Real lo, Real hi) const = 0;
  /// Half-width around the mean beyond which w_axis has no mass that matters (< 1e-15).
  virtual Real support(Index axis) const = 0;
  /// Draws w_axis.
  virtual Real sample(Index axis, std::mt19937_64& rng) const = 0;
  /// {min, max} over means m in [m_lo, m_hi] of interval_probability(axis, m, lo, hi) (lo may be
  /// -infinity, hi +infinity), for the interval abstraction (docs/bounds.md): the true extremes
  /// must lie within. nullopt (the default) if the distribution cannot give them; a bounds solve
  /// is then refused. A distribution that is unimodal and symmetric about c returns
  /// unimodal_interval_bounds(*this, axis, m_lo, m_hi, lo, hi, c).
  virtual std::optional<std::pair<Real, Real>> interval_probability_bounds(Index axis, Real m_lo,
                                                                           Real m_hi, Real lo,
                                                                           Real hi) const {
    (void)axis, (void)m_lo, (void)m_hi, (void)lo, (void)hi;
    return std::nullopt;
  }
};

/// The extremes over m in [m_lo, m_hi] of P(lo <= m + w < hi) for w unimodal and symmetric
/// about `center` on `axis`: the probability then rises and falls in m, peaking where the
/// interval is centred on the mode (m = (lo + hi) / 2 - center), so its minimum is at an end of
/// the range and its maximum at an end or at that peak. (Not rounded outward: the caller adds
/// its margin.)
std::pair<Real, Real> unimodal_interval_bounds(const ProductNoise& noise, Index axis, Real m_lo,
                                               Real m_hi, Real lo, Real hi, Real center);

using Noise = std::variant<GaussianNoise, CorrelatedGaussianNoise, UniformNoise, DiscreteNoise,
                           std::shared_ptr<const ProductNoise>>;

/// Number of axes the noise acts on.
Index noise_dimension(const Noise& noise);
/// Throws ModelError if parameters are invalid (negative sigma, lo > hi, probabilities that are
/// negative or do not sum to 1 within 1e-9, wrong sizes).
void validate_noise(const Noise& noise, Index dimension);
/// Draws one w into `out` (size = dimension).
void sample_noise(const Noise& noise, std::mt19937_64& rng, Real* out);
/// True if the noise is independent across axes (Gaussian diagonal, uniform box, ProductNoise).
bool noise_is_separable(const Noise& noise);

/// P(lo <= m + w_i < hi) for a separable noise on axis i.
Real separable_interval_probability(const Noise& noise, Index axis, Real m, Real lo, Real hi);
/// Half-width of the interval around the mean outside which separable noise on axis i puts no
/// mass that matters (9 sigma: tail mass 2e-19; the uniform's half-width).
Real separable_support(const Noise& noise, Index axis);
/// A bound on the mass separable noise on axis i puts beyond separable_support (both
/// tails): 2.3e-19 for a Gaussian (2 Q(9) = 2.26e-19), 0 for a uniform, 2e-15 for a ProductNoise
/// (its contract).
Real separable_tail_mass(const Noise& noise, Index axis);

/// A box probability under correlated Gaussian noise and a bound on its numerical error.
struct BoxProbability {
  Real value = 0;
  Real error = 0;  ///< bound (d <= 2) or estimate (d >= 3) of |value - exact|
};

/// P(a <= w < b) for w ~ N(0, Sigma) and the box [a, b) (entries may be +-infinity), with
///   d = 1   the normal interval (exact to rounding; error 0);
///   d = 2   Genz's bivariate algorithm (bivariate_normal_upper in core/normal.h) at the four
///           corners, each axis oriented so the box lies mostly above the mean (less
///           cancellation); error = 4 kBivariateNormalError;
///   d = 3   the variable with the smallest interval probability (Genz's first reordering step)
///           by adaptive 31-point Gauss-Kronrod quadrature (Boost.Math) to relative `tolerance`,
///           the other two given it by the bivariate box; error = Kronrod's estimate plus the
///           inner boxes' bound;
///   d >= 4  Genz's separation of variables with variable reordering (A. Genz and F. Bretz,
///           Computation of Multivariate Normal and t Probabilities, Springer 2009, sec. 4.1),
///           integrated by a randomised Richtmyer lattice rule with the baker's transform and
///           10 random shifts, the points doubled until 3.5 standard errors of the 10 estimates
///           are below `tolerance` (or 2^20 evaluations); error = that estimate.
/// Requires d <= 26. tests/model/test_noise.cpp checks all three against independent methods.
BoxProbability gaussian_box_probability(const CorrelatedGaussianNoise& noise,
                                        const Eigen::VectorXd& a_minus_m,
                                        const Eigen::VectorXd& b_minus_m, Real tolerance = 1e-10);

}  // namespace reach
