// SPDX-License-Identifier: Apache-2.0
// The build stage: a typed Spec -> the model, its kernel, the covering sequences of the target
// and safe sets, and the ReachAvoidProblem, each typed node built by its registry entry.
//
// Order: the model, the plugin sections, the sets (with the random-source check), then the
// memory estimate (refused above the limit, before anything large is allocated), then the
// kernel and the covering functions. Errors are SpecErrors at the node they concern.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "reach/assemble/memory_estimate.h"
#include "reach/plugin/model_definition.h"
#include "reach/plugin/registry.h"
#include "reach/problem/reach_avoid_problem.h"
#include "reach/result/problem_description.h"
#include "reach/spec/spec.h"

namespace reach {

struct BuildOptions {
  /// Build the kernel and covering functions (false: models, sets and estimates only, for
  /// `reach check`).
  bool build_kernel = true;
  /// Refuse a problem whose estimated memory exceeds this many bytes (0: 90% of what
  /// memory_budget() leaves: MemAvailable, RLIMIT_AS, cgroup limits).
  double memory_limit_bytes = 0;
  /// What the solve will keep when the caller overrides the spec's "output" (the CLI's --values
  /// and --no-policy): the memory estimate counts these, not the spec's (issue 30: a --prism
  /// solve with --values first_stage --no-policy was refused for every value row and policy).
  std::optional<StoredValues> stored_values;
  std::optional<bool> store_policy;
  /// Solve for interval bounds whatever solver the spec names (`reach solve --bounds`):
  /// load_problem sets the spec's solver to "interval_bounds", keeping its settings.
  bool interval_bounds = false;
  /// Called with a stage name and the fraction done while building (progress output).
  std::function<void(const std::string&, double)> progress;
};

struct BuildTimings {
  double model_seconds = 0;  ///< model, sections (e.g. evader marginals) and sets
  double kernel_seconds = 0;
  double covering_seconds = 0;
  double bounds_seconds = 0;  ///< the interval abstraction and its covering bounds (bounds solves)
};

struct BuiltProblem {
  std::shared_ptr<const ModelDefinition> model;
  /// Null when built with build_kernel = false.
  std::shared_ptr<const ReachAvoidProblem> problem;
  StateSetPtr target_set;  ///< "nothing" for safety
  StateSetPtr safe_set;    ///< "everything" for reach
  Objective objective = Objective::ReachAvoid;
  Index horizon = 0;
  Direction direction = Direction::Sup;
  /// Configured plugin sections, by plugin name.
  std::map<std::string, std::shared_ptr<SectionInstance>> sections;
  ProblemDescription description;
  MemoryEstimate memory;
  KernelBuildReport kernel_report;
  Real covering_standard_error = 0;  ///< largest s.e. of sampled covering functions
  BuildTimings timings;

  /// The section of plugin `name` as its concrete type (std::bad_cast if it is another).
  template <class T>
  const T& section(const std::string& name) const {
    return dynamic_cast<const T&>(*sections.at(name));
  }
};

BuiltProblem build_problem(const Spec& spec, const Registry& registry,
                           const BuildOptions& options = {});

}  // namespace reach
