// SPDX-License-Identifier: Apache-2.0
// An example libreach plugin: the noise type "triangular", w_i ~ symmetric triangular on
// [-a_i, a_i] independently per axis (density (a - |w|) / a^2). It shows the whole plugin
// contract (plugins/README.md): a type of a kind other than "set", its parameter schema, a
// factory that reads a checked node with pointer errors, and the entry point.
#include <cmath>
#include <random>

#include <reach/core/random.h>
#include <reach/plugin/author.h>

namespace {

class TriangularNoise final : public reach::ProductNoise {
 public:
  explicit TriangularNoise(std::vector<double> half_width) : a_(std::move(half_width)) {}
  reach::Index dimension() const override { return static_cast<reach::Index>(a_.size()); }
  double interval_probability(reach::Index axis, double m, double lo, double hi) const override {
    const double a = a_[static_cast<std::size_t>(axis)];
    if (a == 0) return (m >= lo && m < hi) ? 1.0 : 0.0;
    return cdf(a, hi - m) - cdf(a, lo - m);
  }
  double support(reach::Index axis) const override { return a_[static_cast<std::size_t>(axis)]; }
  double sample(reach::Index axis, std::mt19937_64& rng) const override {
    // Inverse CDF of the triangular distribution.
    const double a = a_[static_cast<std::size_t>(axis)];
    const double u = reach::uniform01(rng);  // portable (reach/core/random.h)
    return u < 0.5 ? -a + a * std::sqrt(2 * u) : a - a * std::sqrt(2 * (1 - u));
  }

 private:
  // P(w <= x) for w triangular on [-a, a].
  static double cdf(double a, double x) {
    if (x <= -a) return 0;
    if (x >= a) return 1;
    if (x <= 0) return (x + a) * (x + a) / (2 * a * a);
    return 1 - (a - x) * (a - x) / (2 * a * a);
  }
  std::vector<double> a_;
};

void register_example(reach::Registry& registry) {
  registry.add_plugin({"example", "an example plugin: triangular noise", "1.0", ""});
  registry.add(
      {.kind = reach::TypeKind::NoiseDistribution,
       .name = "triangular",
       .summary = "symmetric triangular noise on [-a, a], independent per axis",
       .parameters = {{.name = "half_width",
                       .type = reach::ParamType::NumberArray,
                       .required = true,
                       .doc = "a_i, one per state axis (0: no noise on that axis)",
                       .unit = "state units",
                       .minimum = 0}},
       .factory = reach::NoiseFactory([](const reach::JsonNode& node, reach::Index dimension) {
         // The reader has checked the type and the minimum; the length needs the model.
         std::vector<double> a =
             reach::read_vector(node.at("half_width"), dimension, "half widths");
         return reach::Noise(std::make_shared<const TriangularNoise>(std::move(a)));
       })});
}

}  // namespace

REACH_PLUGIN_ENTRY(register_example)
