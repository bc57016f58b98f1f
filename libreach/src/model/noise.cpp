// SPDX-License-Identifier: Apache-2.0
#include "reach/model/noise.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Cholesky>

#include "reach/core/error.h"
#include "reach/core/normal.h"
#include "reach/core/random.h"

namespace reach {

namespace {
template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

}  // namespace

CorrelatedGaussianNoise CorrelatedGaussianNoise::make(Eigen::MatrixXd covariance) {
  REACH_THROW_UNLESS(
      covariance.rows() == covariance.cols() && covariance.rows() > 0, ModelError,
      "noise covariance must be square, got " << covariance.rows() << " x " << covariance.cols());
  REACH_THROW_UNLESS(covariance.allFinite(), ModelError, "noise covariance must be finite");
  REACH_THROW_UNLESS((covariance - covariance.transpose()).cwiseAbs().maxCoeff() <=
                         1e-12 * (1 + covariance.cwiseAbs().maxCoeff()),
                     ModelError, "noise covariance must be symmetric");
  Eigen::LLT<Eigen::MatrixXd> llt(covariance);
  REACH_THROW_UNLESS(llt.info() == Eigen::Success, ModelError,
                     "noise covariance is not positive definite (Cholesky factorisation failed; "
                     "for an axis without noise use a diagonal \"sigma\" with a 0 entry)");
  CorrelatedGaussianNoise n;
  n.cholesky = llt.matrixL();
  n.covariance = std::move(covariance);
  return n;
}

Index noise_dimension(const Noise& noise) {
  return std::visit(
      Overloaded{
          [](const GaussianNoise& n) { return static_cast<Index>(n.sigma.size()); },
          [](const CorrelatedGaussianNoise& n) { return static_cast<Index>(n.covariance.rows()); },
          [](const UniformNoise& n) { return static_cast<Index>(n.lo.size()); },
          [](const DiscreteNoise& n) { return static_cast<Index>(n.points.cols()); },
          [](const std::shared_ptr<const ProductNoise>& n) {
            return n ? n->dimension() : Index{0};
          }},
      noise);
}

void validate_noise(const Noise& noise, Index dimension) {
  REACH_THROW_UNLESS(
      noise_dimension(noise) == dimension, ModelError,
      "noise acts on " << noise_dimension(noise) << " axes, the state has " << dimension);
  std::visit(
      Overloaded{
          [](const GaussianNoise& n) {
            for (Eigen::Index i = 0; i < n.sigma.size(); ++i)
              REACH_THROW_UNLESS(
                  std::isfinite(n.sigma(i)) && n.sigma(i) >= 0, ModelError,
                  "noise sigma[" << i << "] = " << n.sigma(i) << " must be a finite number >= 0");
          },
          [](const CorrelatedGaussianNoise& n) {
            REACH_THROW_UNLESS(n.cholesky.rows() == n.covariance.rows(), ModelError,
                               "correlated noise: build it with CorrelatedGaussianNoise::make");
          },
          [](const UniformNoise& n) {
            REACH_THROW_UNLESS(n.lo.size() == n.hi.size(), ModelError,
                               "uniform noise: lo and hi differ in length");
            for (Eigen::Index i = 0; i < n.lo.size(); ++i)
              REACH_THROW_UNLESS(
                  std::isfinite(n.lo(i)) && std::isfinite(n.hi(i)) && n.lo(i) <= n.hi(i),
                  ModelError,
                  "uniform noise: need lo <= hi on axis " << i << ", got lo = " << n.lo(i)
                                                          << ", hi = " << n.hi(i));
          },
          [](const DiscreteNoise& n) {
            REACH_THROW_UNLESS(n.points.rows() == n.probabilities.size() && n.points.rows() > 0,
                               ModelError,
                               "discrete noise: " << n.points.rows() << " points but "
                                                  << n.probabilities.size() << " probabilities");
            REACH_THROW_UNLESS(n.points.allFinite(), ModelError,
                               "discrete noise: points must be finite");
            Real sum = 0;
            for (Eigen::Index j = 0; j < n.probabilities.size(); ++j) {
              REACH_THROW_UNLESS(n.probabilities(j) >= 0 && n.probabilities(j) <= 1, ModelError,
                                 "discrete noise: probability " << n.probabilities(j)
                                                                << " of point " << j
                                                                << " is not in [0, 1]");
              sum += n.probabilities(j);
            }
            REACH_THROW_UNLESS(std::abs(sum - 1) <= 1e-9, ModelError,
                               "discrete noise: probabilities sum to " << sum << ", expected 1");
          },
          [](const std::shared_ptr<const ProductNoise>& n) {
            REACH_THROW_UNLESS(n != nullptr, ModelError, "product noise: no distribution");
            for (Index i = 0; i < n->dimension(); ++i) {
              const Real r = n->support(i);
              REACH_THROW_UNLESS(std::isfinite(r) && r >= 0, ModelError,
                                 "product noise: support of axis " << i << " is " << r
                                                                   << ", expected finite >= 0");
            }
          }},
      noise);
}

void sample_noise(const Noise& noise, std::mt19937_64& rng, Real* out) {
  std::visit(Overloaded{[&](const GaussianNoise& n) {
                          for (Eigen::Index i = 0; i < n.sigma.size(); ++i)
                            out[i] = n.sigma(i) * standard_normal(rng);
                        },
                        [&](const CorrelatedGaussianNoise& n) {
                          Eigen::VectorXd z(n.cholesky.rows());
                          for (Eigen::Index i = 0; i < z.size(); ++i)
                            z(i) = standard_normal(rng);
                          Eigen::VectorXd w = n.cholesky * z;
                          for (Eigen::Index i = 0; i < w.size(); ++i)
                            out[i] = w(i);
                        },
                        [&](const UniformNoise& n) {
                          for (Eigen::Index i = 0; i < n.lo.size(); ++i)
                            out[i] = n.lo(i) + (n.hi(i) - n.lo(i)) * uniform01(rng);
                        },
                        [&](const DiscreteNoise& n) {
                          Real v = uniform01(rng), c = 0;
                          Eigen::Index j = 0;
                          for (; j + 1 < n.probabilities.size(); ++j) {
                            c += n.probabilities(j);
                            if (v < c) break;
                          }
                          for (Eigen::Index i = 0; i < n.points.cols(); ++i)
                            out[i] = n.points(j, i);
                        },
                        [&](const std::shared_ptr<const ProductNoise>& n) {
                          for (Index i = 0; i < n->dimension(); ++i)
                            out[i] = n->sample(i, rng);
                        }},
             noise);
}

bool noise_is_separable(const Noise& noise) {
  return std::holds_alternative<GaussianNoise>(noise) ||
         std::holds_alternative<UniformNoise>(noise) ||
         std::holds_alternative<std::shared_ptr<const ProductNoise>>(noise);
}

Real separable_interval_probability(const Noise& noise, Index axis, Real m, Real lo, Real hi) {
  if (const auto* g = std::get_if<GaussianNoise>(&noise)) {
    const Real s = g->sigma(axis);
    if (s == 0) return (m >= lo && m < hi) ? 1.0 : 0.0;
    return normal_interval((lo - m) / s, (hi - m) / s);
  }
  if (const auto* p = std::get_if<std::shared_ptr<const ProductNoise>>(&noise))
    return (*p)->interval_probability(axis, m, lo, hi);
  const auto& u = std::get<UniformNoise>(noise);
  const Real a = m + u.lo(axis), b = m + u.hi(axis);
  if (a == b) return (a >= lo && a < hi) ? 1.0 : 0.0;
  const Real overlap = std::min(b, hi) - std::max(a, lo);
  return overlap > 0 ? overlap / (b - a) : 0.0;
}

Real separable_support(const Noise& noise, Index axis) {
  if (const auto* g = std::get_if<GaussianNoise>(&noise)) return 9.0 * g->sigma(axis);
  if (const auto* p = std::get_if<std::shared_ptr<const ProductNoise>>(&noise))
    return (*p)->support(axis);
  const auto& u = std::get<UniformNoise>(noise);
  return std::max(std::abs(u.lo(axis)), std::abs(u.hi(axis)));
}

Real separable_tail_mass(const Noise& noise, Index axis) {
  if (const auto* g = std::get_if<GaussianNoise>(&noise)) return g->sigma(axis) == 0 ? 0 : 2.3e-19;
  if (std::holds_alternative<std::shared_ptr<const ProductNoise>>(noise)) return 2e-15;
  return 0;
}

std::pair<Real, Real> unimodal_interval_bounds(const ProductNoise& noise, Index axis, Real m_lo,
                                               Real m_hi, Real lo, Real hi, Real center) {
  const Real a = noise.interval_probability(axis, m_lo, lo, hi);
  const Real b = noise.interval_probability(axis, m_hi, lo, hi);
  Real top = std::max(a, b);
  if (std::isfinite(lo) && std::isfinite(hi)) {
    const Real peak = lo + (hi - lo) / 2 - center;
    if (peak > m_lo && peak < m_hi)
      top = std::max(top, noise.interval_probability(axis, peak, lo, hi));
  }
  return {std::min(a, b), top};
}

}  // namespace reach
