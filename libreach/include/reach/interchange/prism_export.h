// SPDX-License-Identifier: Apache-2.0
// Exporting a reach-avoid or safety problem to PRISM's explicit MDP format, so that PRISM or
// Storm computes the same V_0 with one property (docs/interchange.md, "Export").
//
// Covering functions are probabilities, not labels, so the problem is encoded exactly:
//   labels         deterministic time-invariant sets: the kernel as it is, labels "target" and
//                  "safe", P=? [ "safe" U<=N "target" ] (reach: F<=N, safety: G<=N). n states
//                  (+1 sink where rows lose mass)
//   absorbing      random time-invariant sets: from x under a, go to "goal" with p_K(x), to
//                  "fail" with 1 - p_K'(x), and to y with (p_K'(x) - p_K(x)) Q(y|x,a);
//                  P=? [ F<=N+1 "goal" ]. n + 2 states, nnz + 2 * rows transitions. Safety:
//                  P=? [ G<=N+1 !"fail" ], with a "lost" state one step before "fail" for mass
//                  leaving the model (which the last step must not count).
//   time_expanded  sets that change with k: states (k, x), k = 0..N, and the same construction
//                  from step k to k+1; (N+1) n + 2 states, about N (nnz + 2 rows) transitions
// Each step of the encoding is one step of the problem: the values are identical up to rounding.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "reach/interchange/labelled_model.h"
#include "reach/interchange/prism_explicit.h"
#include "reach/problem/reach_avoid_problem.h"

namespace reach {

enum class PrismEncoding { Auto, Labels, Absorbing, TimeExpanded };
inline constexpr std::pair<std::string_view, PrismEncoding> kPrismEncodingNames[] = {
    {"auto", PrismEncoding::Auto},
    {"labels", PrismEncoding::Labels},
    {"absorbing", PrismEncoding::Absorbing},
    {"time_expanded", PrismEncoding::TimeExpanded}};
std::string_view to_string(PrismEncoding e);

struct PrismEncoded {
  LabelledModel model;
  std::string property;  ///< e.g. Pmax=? [ "safe" U<=9 "target" ]
  PrismEncoding encoding = PrismEncoding::Labels;
  /// The exported state of each original state at step 0 (the same index in every encoding).
  std::vector<StateId> initial_states;
};

/// Encodes `problem`. Auto picks labels, absorbing or time_expanded (the smallest exact one).
/// `action_labels[a]` names action a (made into an identifier); `initial_states` become the
/// "init" label (state 0 if empty). Throws UnsupportedError if the encoding cannot express the
/// problem (labels with random sets; time_expanded for an unbounded horizon). An unbounded
/// problem gets an unbounded property (F "goal", G !"fail", "safe" U "target"). `row_names`, if
/// given (one per row of the kernel), names each choice instead: an imported model's own action
/// names, which differ between states for one choice index ("" leaves a choice unnamed).
PrismEncoded encode_for_prism(const ReachAvoidProblem& problem,
                              const std::vector<std::string>& action_labels,
                              const std::vector<Index>& initial_states,
                              PrismEncoding encoding = PrismEncoding::Auto,
                              const std::vector<std::string>* row_names = nullptr);

/// encode_for_prism, then PREFIX.tra/.lab/.sta and PREFIX.props (the property). Returns the
/// encoding; `written` receives the paths. Every target is checked before any file is written
/// and all are written before any is named: a failure leaves all the old files.
PrismEncoded export_prism(const ReachAvoidProblem& problem,
                          const std::vector<std::string>& action_labels,
                          const std::vector<Index>& initial_states,
                          const std::filesystem::path& prefix,
                          PrismEncoding encoding = PrismEncoding::Auto,
                          ExplicitFormat format = ExplicitFormat::Prism,
                          std::vector<std::filesystem::path>* written = nullptr,
                          const std::vector<std::string>* row_names = nullptr);

/// encode_for_prism, then the encoded model as Matrix Market: PREFIX.mtx and PREFIX.groups.mtx
/// (io/matrix_market.h), PREFIX.lab (PRISM's labels, "init" among them) and PREFIX.props. Rows
/// that lose mass (a grid's edge) lead to the encoding's sink, so every row sums to 1 and
/// `reach solve --mm PREFIX.mtx PREFIX.groups.mtx --labels PREFIX.lab --property "$(cat
/// PREFIX.props)"` gives the same V_0 (docs/interchange.md).
PrismEncoded export_matrix_market(const ReachAvoidProblem& problem,
                                  const std::vector<std::string>& action_labels,
                                  const std::vector<Index>& initial_states,
                                  const std::filesystem::path& prefix,
                                  PrismEncoding encoding = PrismEncoding::Auto,
                                  std::vector<std::filesystem::path>* written = nullptr,
                                  const std::vector<std::string>* row_names = nullptr);

/// Writes a model's labels alone, as PRISM's or Storm's .lab (whole or not at all).
void write_explicit_labels(const LabelledModel& m, const std::filesystem::path& file,
                           ExplicitFormat format = ExplicitFormat::Prism);

}  // namespace reach
