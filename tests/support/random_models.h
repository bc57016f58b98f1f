// SPDX-License-Identifier: Apache-2.0
// Random finite models for property tests. Seeded: the same seed gives the same model.
#pragma once

#include <memory>
#include <random>
#include <vector>

#include "reach/model/kernel_builder.h"
#include "reach/problem/reach_avoid_problem.h"

namespace reach::test {

struct RandomModelOptions {
  Index min_states = 2, max_states = 12;
  Index max_actions = 3;
  Index max_successors = 4;
  bool stochastic = true;  ///< rows sum to 1; otherwise each row loses up to 20% of its mass
};

inline std::shared_ptr<const TransitionKernel> random_kernel(std::mt19937_64& g,
                                                             const RandomModelOptions& o = {}) {
  std::uniform_int_distribution<Index> states(o.min_states, o.max_states);
  const Index n = states(g);
  std::uniform_int_distribution<Index> actions(1, o.max_actions);
  const Index m = actions(g);
  std::uniform_real_distribution<Real> u(0.0, 1.0);
  std::uniform_int_distribution<Index> succ(1, o.max_successors);
  std::uniform_int_distribution<Index> pick(0, n - 1);
  KernelBuilder b(n, m);
  for (Index s = 0; s < n; ++s) {
    // Each action enabled with probability 0.7; at least one enabled.
    std::vector<ActionId> enabled;
    for (ActionId a = 0; a < static_cast<ActionId>(m); ++a)
      if (u(g) < 0.7) enabled.push_back(a);
    if (enabled.empty()) enabled.push_back(static_cast<ActionId>(pick(g) % m));
    for (ActionId a : enabled) {
      Index k = succ(g);
      std::vector<Real> w(static_cast<std::size_t>(k));
      Real total = 0;
      for (auto& x : w)
        total += (x = u(g) + 1e-3);
      Real mass = o.stochastic ? 1.0 : 0.8 + 0.2 * u(g);
      for (auto& x : w)
        b.add(s, a, pick(g), x / total * mass);
    }
  }
  return std::make_shared<const TransitionKernel>(b.build());
}

/// Dense random covering functions with target <= safe.
inline std::pair<CoveringFunction, CoveringFunction> random_pair(std::mt19937_64& g, Index n) {
  std::uniform_real_distribution<Real> u(0.0, 1.0);
  std::vector<Real> target(static_cast<std::size_t>(n)), safe(static_cast<std::size_t>(n));
  for (std::size_t x = 0; x < target.size(); ++x) {
    Real a = u(g), c = u(g);
    // A third of the states get deterministic values, so indicator-like cases are covered.
    if (c < 0.15)
      a = 0, c = 0;
    else if (c < 0.3)
      a = 0, c = 1;
    target[x] = std::min(a, c) * (u(g) < 0.5 ? 0.3 : 1.0);
    safe[x] = std::max(a, c);
  }
  return {CoveringFunction::dense(target), CoveringFunction::dense(safe)};
}

}  // namespace reach::test
