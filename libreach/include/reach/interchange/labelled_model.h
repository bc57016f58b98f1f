// SPDX-License-Identifier: Apache-2.0
// A finite model as probabilistic model checkers exchange it: a kernel whose rows are the
// choices of each state, atomic propositions (labels) on the states, the initial states, and
// optionally the variable values of each state.
//
// Imported models (io/prism_explicit.h, io/matrix_market.h) and exported ones (io/prism_export.h)
// are both this type. A state's choices are its rows in kernel order: the action id of a row is
// its choice index within the state (0, 1, ...), as in PRISM's .tra files; the names after the
// probabilities, if the file gives them, are kept per row in `choice_name`.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "reach/core/types.h"
#include "reach/model/transition_kernel.h"

namespace reach {

/// PRISM's model types that an explicit file can hold (CTMCs and Markov automata are refused).
enum class LabelledModelKind { Mdp, Dtmc };

struct LabelledModel {
  LabelledModelKind kind = LabelledModelKind::Mdp;
  std::shared_ptr<const TransitionKernel> kernel;
  /// Distinct action names, in order of first appearance; "" stands for the choices a file
  /// leaves unnamed where others are named (PRISM writes no name on the self-loops it adds).
  std::vector<std::string> action_names;
  /// Per row, an index into action_names; empty if no line names its action.
  std::vector<std::uint32_t> row_action_name;
  /// Label names, in declaration order, and the states carrying each (ascending).
  std::vector<std::string> label_names;
  std::vector<std::vector<StateId>> label_states;
  /// The states labelled "init" (state 0 if the model came without labels).
  std::vector<StateId> initial_states;
  /// Variable names and, per state, its values as written, e.g. "(1,0)" (empty if no .sta).
  std::vector<std::string> variables;
  std::vector<std::string> valuations;

  Index num_states() const { return kernel->num_states(); }
  /// The states carrying `label`, or null if no such label is declared.
  const std::vector<StateId>* label(std::string_view name) const;
  /// The name of a row's action ("" if unnamed).
  std::string_view action_name(Index row) const;
};

}  // namespace reach
