#include "reach/builtin/builtin_types.h"
#include "reach/solve/backward_recursion.h"
#include "reach/solve/unbounded.h"

namespace reach {

namespace detail {

void register_builtin_solvers(Registry& r) {
  r.add({.kind = TypeKind::Solver,
         .name = "backward_recursion",
         .summary = "dynamic programming over k = N-1..0 (paper eqs. (7), (8)); sup or inf",
         .parameters = {{.name = "threads",
                         .type = ParamType::Integer,
                         .doc = "worker threads for a sweep (0: all); results do not depend on it",
                         .default_value = 1,
                         .minimum = 0,
                         .maximum = 1024}},
         .factory = SolverFactory([] { return std::make_shared<const BackwardRecursion>(); })});
  const Parameter max_iterations{.name = "max_iterations",
                                 .type = ParamType::Integer,
                                 .doc = "give up (an error) after this many iterations",
                                 .default_value = 1'000'000,
                                 .minimum = 1,
                                 .maximum = 1e12};
  r.add({.kind = TypeKind::Solver,
         .name = "policy_iteration",
         .summary = "unbounded horizon: Prob0/Prob1 graph analysis, then policy iteration whose "
                    "evaluations solve (I - P_mu) x = b with UMFPACK (exact up to rounding)",
         .parameters = {max_iterations},
         .factory = SolverFactory([] { return std::make_shared<const PolicyIteration>(); })});
  r.add({.kind = TypeKind::Solver,
         .name = "interval_iteration",
         .summary = "unbounded horizon: Prob0/Prob1 graph analysis, end components collapsed, "
                    "then value iteration from below and above until the bounds are within 2 * "
                    "precision",
         .parameters = {{.name = "precision",
                         .type = ParamType::Number,
                         .doc = "the reported value is within this of the true one (absolute)",
                         .default_value = 1e-6,
                         .minimum = 1e-15,
                         .maximum = 0.5},
                        max_iterations},
         .factory = SolverFactory([] { return std::make_shared<const IntervalIteration>(); })});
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
