// SPDX-License-Identifier: Apache-2.0
// The built-in noise types of grid models (the w of x' = f(x, u) + w).
#include <cmath>
#include <iomanip>
#include <sstream>

#include "reach/builtin/builtin_types.h"
#include "reach/core/error.h"
#include "reach/core/format.h"
#include "reach/json/read_helpers.h"

namespace reach::detail {

void register_builtin_noise(Registry& r) {
  r.add({.kind = TypeKind::NoiseDistribution,
         .name = "gaussian",
         .summary = "Gaussian noise: independent per axis (sigma or variance) or correlated "
                    "(covariance); integrated exactly over cells",
         .parameters = {{.name = "sigma",
                         .type = ParamType::NumberArray,
                         .doc = "standard deviations, one per axis",
                         .minimum = 0},
                        {.name = "variance",
                         .type = ParamType::NumberArray,
                         .doc = "variances, one per axis",
                         .minimum = 0},
                        {.name = "covariance",
                         .type = ParamType::Matrix,
                         .doc = "a d x d covariance (symmetric positive definite)"}},
         .exactly_one_of = {{"sigma", "variance", "covariance"}},
         .factory = NoiseFactory([](const JsonNode& node, Index d) -> Noise {
           if (auto s = node.find("sigma")) {
             auto v = read_vector(*s, d, "standard deviations");
             for (std::size_t i = 0; i < v.size(); ++i)
               if (v[i] < 0) s->at(i).fail_expected("a standard deviation >= 0");
             return GaussianNoise{Eigen::Map<Eigen::VectorXd>(v.data(), d)};
           }
           if (auto s = node.find("variance")) {
             auto v = read_vector(*s, d, "variances");
             for (std::size_t i = 0; i < v.size(); ++i) {
               if (v[i] < 0) s->at(i).fail_expected("a variance >= 0");
               v[i] = std::sqrt(v[i]);
             }
             return GaussianNoise{Eigen::Map<Eigen::VectorXd>(v.data(), d)};
           }
           JsonNode c = node.at("covariance");
           Eigen::MatrixXd cov = read_matrix(c, d, d, "a covariance");
           try {
             return CorrelatedGaussianNoise::make(cov);
           } catch (const ModelError& e) {
             c.fail(e.what());
           }
         })});
  r.add({.kind = TypeKind::NoiseDistribution,
         .name = "uniform",
         .summary = "uniform noise on the box [lo, hi]",
         .parameters = {{.name = "lo",
                         .type = ParamType::NumberArray,
                         .required = true,
                         .doc = "lower bounds, one per axis"},
                        {.name = "hi",
                         .type = ParamType::NumberArray,
                         .required = true,
                         .doc = "upper bounds, one per axis"}},
         .factory = NoiseFactory([](const JsonNode& node, Index d) -> Noise {
           auto lo = read_vector(node.at("lo"), d, "lower noise bounds");
           auto hi = read_vector(node.at("hi"), d, "upper noise bounds");
           for (Index i = 0; i < d; ++i)
             if (lo[static_cast<std::size_t>(i)] > hi[static_cast<std::size_t>(i)])
               node.at("hi")
                   .at(static_cast<std::size_t>(i))
                   .fail_expected("a bound >= lo = " + round_trip(lo[static_cast<std::size_t>(i)]));
           return UniformNoise{Eigen::Map<Eigen::VectorXd>(lo.data(), d),
                               Eigen::Map<Eigen::VectorXd>(hi.data(), d)};
         })});
  r.add({.kind = TypeKind::NoiseDistribution,
         .name = "discrete",
         .summary = "w = points[j] with probability probabilities[j]",
         .parameters =
             {{.name = "points", .type = ParamType::Matrix, .required = true, .doc = "#points x d"},
              {.name = "probabilities",
               .type = ParamType::NumberArray,
               .required = true,
               .doc = "one per point, summing to 1",
               .minimum = 0,
               .maximum = 1}},
         .factory = NoiseFactory([](const JsonNode& node, Index d) -> Noise {
           JsonNode probs = node.at("probabilities");
           const auto count = static_cast<Index>(probs.array_size());
           if (count == 0) probs.fail_expected("a non-empty array of probabilities");
           DiscreteNoise n;
           n.points = read_matrix(node.at("points"), count, d, "noise points");
           n.probabilities.resize(count);
           Real sum = 0;
           for (Index j = 0; j < count; ++j)
             sum += n.probabilities(j) = probs.at(static_cast<std::size_t>(j)).as_probability();
           if (std::abs(sum - 1) > 1e-9)
             probs.fail("probabilities sum to " + round_trip(sum) + ", expected 1");
           return n;
         })});
  r.add({.kind = TypeKind::NoiseDistribution,
         .name = "none",
         .summary = "no noise (deterministic dynamics)",
         .factory = NoiseFactory([](const JsonNode&, Index d) -> Noise {
           return GaussianNoise{Eigen::VectorXd::Zero(d)};
         })});
}

}  // namespace reach::detail
