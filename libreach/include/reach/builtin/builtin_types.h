// SPDX-License-Identifier: Apache-2.0
// libreach's own spec types, registered exactly as a plugin registers its types: through
// Registry::add(). `reach describe` lists them with their parameters.
//   model     explicit, grid, prism, matrix_market
//   dynamics  affine, expression
//   noise     gaussian, uniform, discrete, none
//   set       states, covering (explicit models); label (imported models); box, ball, polytope,
//   expression, modes,
//             random_ball (grid models); everything, nothing, union, intersection, complement,
//             time_indexed, terminal, ref (both)
//   solver    backward_recursion, policy_iteration, interval_iteration
#pragma once

#include "reach/plugin/registry.h"

namespace reach {

void register_builtin_types(Registry& registry);
/// A registry holding the built-in types only.
Registry builtin_registry();

namespace detail {
void register_builtin_models(Registry& registry);
void register_builtin_imported_models(Registry& registry);
void register_builtin_dynamics(Registry& registry);
void register_builtin_noise(Registry& registry);
void register_builtin_sets(Registry& registry);
void register_builtin_solvers(Registry& registry);
}  // namespace detail

}  // namespace reach
