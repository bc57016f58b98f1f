#include "reach/build/builtin_types.h"
#include "reach/solve/backward_recursion.h"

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
}

}  // namespace detail

void register_builtin_types(Registry& registry) {
  detail::register_builtin_models(registry);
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
