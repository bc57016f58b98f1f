// SPDX-License-Identifier: Apache-2.0
#include "reach/bounds/interval_bounds.h"
#include "reach/builtin/builtin_types.h"
#include "reach/solve/backward_recursion.h"
#include "reach/solve/unbounded.h"

namespace reach {

namespace detail {

void register_builtin_solvers(Registry& r) {
  // Each solver's parameters are the settings it reads, from SolverSettings::visit (their docs,
  // defaults and ranges are written there once).
  r.add({.kind = TypeKind::Solver,
         .name = "backward_recursion",
         .summary = "dynamic programming over k = N-1..0 (paper eqs. (7), (8)); sup or inf",
         .parameters = settings_parameters(SettingPlace::Solver, {"threads"}),
         .factory = SolverFactory([] { return std::make_shared<const BackwardRecursion>(); })});
  r.add({.kind = TypeKind::Solver,
         .name = "policy_iteration",
         .summary = "unbounded horizon: Prob0/Prob1 graph analysis, then policy iteration whose "
                    "evaluations solve (I - P_mu) x = b with " +
                    std::string(PolicyIteration::linear_solver()) + " (exact up to rounding)",
         .parameters = settings_parameters(SettingPlace::Solver, {"max_iterations"}),
         .factory = SolverFactory([] { return std::make_shared<const PolicyIteration>(); })});
  r.add({.kind = TypeKind::Solver,
         .name = "interval_iteration",
         .summary = "unbounded horizon: Prob0/Prob1 graph analysis, end components collapsed, "
                    "then value iteration from below and above until the bounds are within 2 * "
                    "precision",
         .parameters = settings_parameters(SettingPlace::Solver, {"precision", "max_iterations"}),
         .factory = SolverFactory([] { return std::make_shared<const IntervalIteration>(); })});
  r.add({.kind = TypeKind::Solver,
         .name = "interval_bounds",
         .summary = "grid models: the grid value and guaranteed lower and upper bounds on the "
                    "continuous system's value, from an interval abstraction of the cells as "
                    "regions (docs/bounds.md); the policy maximises the lower bound (min: "
                    "minimises the upper)",
         .parameters = settings_parameters(
             SettingPlace::Solver, {"threads", "precision", "max_iterations", "abstraction"}),
         .factory = SolverFactory([] { return std::make_shared<const IntervalBoundsSolver>(); })});
}

}  // namespace detail

void register_builtin_types(Registry& registry) {
  detail::register_builtin_models(registry);
  detail::register_builtin_imported_models(registry);
  detail::register_builtin_dynamics(registry);
  detail::register_builtin_noise(registry);
  detail::register_builtin_sets(registry);
  detail::register_builtin_solvers(registry);
}

Registry builtin_registry() {
  Registry r;
  register_builtin_types(r);
  return r;
}

}  // namespace reach
