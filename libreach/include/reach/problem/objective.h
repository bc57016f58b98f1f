// The objectives of a reach-avoid problem, and what they are to the recursion: per-step
// coefficients of paper eqs. (7), (8),
//   V_N = terminal,   V_k = a_k + b_k * opt_a H(x, a, V_{k+1})   (k = N-1 .. 0)
//
//   objective    a_k           a_k + b_k      terminal V_N   meaning
//   reach        p_{K_k}       1              p_{K_N}        reach K within N steps
//   reach_avoid  p_{K_k}       p_{K'_k}       p_{K_N}        reach K before leaving K' (eq. (4))
//   safety       0             p_{S_k}        p_{S_N}        stay in S at every step 0..N
//
// Solvers read the coefficients (ReachAvoidProblem::coefficients, terminal) and never branch on
// the objective; only what an objective *means* differs (the unbounded solvers' graph analysis,
// the exporters' labels), and those switch on this one enum.
#pragma once

#include <string_view>
#include <utility>

namespace reach {

enum class Objective { Reach, ReachAvoid, Safety };

/// The names of the objectives in specs, the CLI, C, Python and results (one vocabulary).
inline constexpr std::pair<std::string_view, Objective> kObjectiveNames[] = {
    {"reach", Objective::Reach},
    {"reach_avoid", Objective::ReachAvoid},
    {"safety", Objective::Safety}};

inline std::string_view to_string(Objective objective) {
  for (const auto& [name, value] : kObjectiveNames)
    if (value == objective) return name;
  return "?";
}

/// True if the objective has a target set K (reach, reach_avoid).
inline bool has_target(Objective objective) { return objective != Objective::Safety; }
/// True if the objective has a safe set K' or S (reach_avoid, safety).
inline bool has_safe_set(Objective objective) { return objective != Objective::Reach; }

}  // namespace reach
