// SPDX-License-Identifier: Apache-2.0
// What the result files say about the problem besides its numbers: the model's type, the
// action labels, the initial states V_0 is reported at, and the model's own facts (grid axes,
// truncation). The build stage fills it; the writer and the CLI read it.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "reach/core/types.h"

namespace reach {

/// A state at which V_0 is reported (and from which `reach simulate` starts).
struct InitialState {
  Index state = 0;                ///< flat state index
  std::string label;              ///< state name, or the point and mode as written
  std::vector<Real> point;        ///< grid models: the continuous point (before mapping to a cell)
  Index mode = 0;                 ///< grid models: the discrete mode
  std::string mode_name;          ///< grid models with several modes
  std::vector<Real> cell_center;  ///< grid models: the center of the cell the point lies in
};

struct ProblemDescription {
  std::string name;        ///< the spec's "name", or its file stem
  std::string model_type;  ///< "explicit", "grid", or a plugin's model type
  std::string objective;   ///< "reach", "reach_avoid", "safety"
  std::vector<std::string> action_labels;
  std::vector<InitialState> initial_states;
  nlohmann::json model = nlohmann::json::object();  ///< ModelDefinition::describe()
  nlohmann::json build = nlohmann::json::object();  ///< truncation, covering s.e., sections
};

}  // namespace reach
