// SPDX-License-Identifier: Apache-2.0
// The objectives of a reach-avoid problem, and what they are to the recursion: per-step
// coefficients of paper eqs. (7), (8),
//   V_N = terminal,   V_k = a_k + b_k * opt_a H(x, a, V_{k+1})   (k = N-1 .. 0)
//
//   objective    a_k           a_k + b_k      terminal V_N   meaning
//   reach        p_{K_k}       1              p_{K_N}        reach K within N steps
//   reach_avoid  p_{K_k}       p_{K'_k}       p_{K_N}        reach K before leaving K' (eq. (4))
//   safety       0             p_{S_k}        p_{S_N}        stay in S at every step 0..N
//
// The table kObjectives is the one description of them: which sets a spec gives (and what they
// mean, for the schema), and which set V_N is the covering function of. Solvers read the
// coefficients (ReachAvoidProblem::coefficients, terminal) and never branch on the objective;
// simulations decide an episode from the same three sets (sim/verdict.h). Only what an
// objective means beyond its coefficients switches on this enum: the unbounded solvers' fixed
// point (least for reach, greatest for safety) and the exporters' labels.
#pragma once

#include <string_view>
#include <utility>

namespace reach {

enum class Objective { Reach, ReachAvoid, Safety };

/// Which set V_N = terminal is the covering function of.
enum class TerminalSet { Target, Safe };

struct ObjectiveTraits {
  Objective objective;
  std::string_view name;        ///< in specs, the CLI, C, Python and results
  std::string_view target_doc;  ///< the target's meaning ("" if the objective has none)
  std::string_view safe_doc;    ///< the safe set's meaning ("" if the objective has none)
  TerminalSet terminal;
};

/// The one table of the objectives.
inline constexpr ObjectiveTraits kObjectives[] = {
    {Objective::Reach, "reach", "the target set K_k", "", TerminalSet::Target},
    {Objective::ReachAvoid, "reach_avoid", "the target set K_k", "the safe set K'_k (contains K_k)",
     TerminalSet::Target},
    {Objective::Safety, "safety", "", "the set S_k to stay in at every step", TerminalSet::Safe},
};

/// The names of the objectives, for enum tables (JsonNode::as_enum).
inline constexpr std::pair<std::string_view, Objective> kObjectiveNames[] = {
    {kObjectives[0].name, kObjectives[0].objective},
    {kObjectives[1].name, kObjectives[1].objective},
    {kObjectives[2].name, kObjectives[2].objective}};

constexpr const ObjectiveTraits& traits(Objective objective) {
  for (const auto& t : kObjectives)
    if (t.objective == objective) return t;
  return kObjectives[0];
}

inline std::string_view to_string(Objective objective) {
  return traits(objective).name;
}

/// True if the objective has a target set K (reach, reach_avoid).
constexpr bool has_target(Objective objective) {
  return !traits(objective).target_doc.empty();
}
/// True if the objective has a safe set K' or S (reach_avoid, safety).
constexpr bool has_safe_set(Objective objective) {
  return !traits(objective).safe_doc.empty();
}
constexpr TerminalSet terminal_set(Objective objective) {
  return traits(objective).terminal;
}

}  // namespace reach
