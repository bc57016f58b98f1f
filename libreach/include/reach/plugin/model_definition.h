// SPDX-License-Identifier: Apache-2.0
// A model as the build stage sees it, whatever its type: its states as sets see them, its
// actions, a kernel to build, and the initial states a spec names.
//
// The built-in "explicit" and "grid" model types implement it; so may a plugin's model type.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "reach/json/json_node.h"
#include "reach/model/action_space.h"
#include "reach/model/grid_model.h"
#include "reach/model/kernel_operator.h"
#include "reach/model/transition_kernel.h"
#include "reach/result/problem_description.h"
#include "reach/sets/covering_sequence.h"
#include "reach/sets/state_set.h"

namespace reach {

/// The names set types may refer to. A grid model's states are points (x, q) on named axes in
/// named modes; an explicit model's states have names, and a state s is the point x = (s).
struct SetSpace {
  std::vector<std::string> axis_names;
  std::vector<std::string> mode_names;
  std::vector<std::string> state_names;  ///< explicit models

  std::optional<Index> axis(std::string_view name) const;
  std::optional<Index> mode(std::string_view name) const;
  std::optional<Index> state(std::string_view name) const;
};

/// A built kernel: any KernelOperator (model/kernel_operator.h). An explicit matrix
/// (TransitionKernel), a factored grid kernel that is never stored as one, or a plugin's own
/// operator: every solver takes it through the same seam.
struct BuiltKernel {
  std::shared_ptr<const KernelOperator> kernel;
  KernelBuildReport report;
};

class ModelDefinition {
 public:
  virtual ~ModelDefinition() = default;
  /// The registry name of its type ("explicit", "grid").
  virtual std::string type() const = 0;
  virtual Index num_states() const = 0;
  virtual const ActionSpace& actions() const = 0;
  virtual const SetSpace& set_space() const = 0;
  /// The covering functions of `set` on the states, k = 0..horizon.
  virtual CoveringSequence covering(const StateSet& set, Index horizon) const = 0;
  /// Kernel nonzeros expected before building (memory estimate).
  virtual NonzeroEstimate estimate_nonzeros() const = 0;
  /// Builds the kernel; `progress(fraction)` now and then if given.
  virtual BuiltKernel build_kernel(const std::function<void(double)>& progress) const = 0;
  /// The state named by an entry of /report/initial_states (SpecError at `node` if invalid).
  virtual InitialState initial_state(const JsonNode& node) const = 0;
  /// Model facts for summary.json (grid axes, state order, ...).
  virtual nlohmann::json describe() const = 0;
  /// The continuous model behind a grid abstraction (simulation, plugins), or null.
  virtual const GridModel* grid_model() const { return nullptr; }
  /// The states carrying the atomic proposition `name` (ascending), or null if the model has
  /// no such label. Imported models (PRISM, Storm, Matrix Market) have labels.
  virtual const std::vector<StateId>* label(std::string_view /*name*/) const { return nullptr; }
  /// The declared labels, for messages.
  virtual std::vector<std::string> label_names() const { return {}; }
  /// Where V_0 is reported when the spec lists no initial states (imported models: the states
  /// labelled "init").
  virtual std::vector<InitialState> default_initial_states() const { return {}; }
};

}  // namespace reach
