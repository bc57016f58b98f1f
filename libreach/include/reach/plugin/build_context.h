// SPDX-License-Identifier: Apache-2.0
// What a factory may ask of the spec being built: nested nodes built through the registry,
// named sets, the model's names, random sources, and plugin sections.
//
// Random sets must say which random object they draw from, with random_source(key): the same
// key gives the same leaf id, so a random object used twice in one set expression is recognised
// (the covering function of the combination would need the dependence between the uses) and a
// simulation draws it once per step. Built-in random balls use their node's JSON pointer; the
// surveillance plugin uses "surveillance/evader/NAME".
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "reach/json/json_node.h"
#include "reach/model/action_space.h"
#include "reach/model/dynamics.h"
#include "reach/model/noise.h"
#include "reach/sets/state_set.h"
#include "reach/space/grid.h"

namespace reach {

class ModelDefinition;
struct SetSpace;

/// A plugin's configured section ("surveillance": {...}), built once per spec; its set
/// factories find it with BuildContext::section().
class SectionInstance {
 public:
  virtual ~SectionInstance() = default;
  /// Facts for summary.json (e.g. timings), or null.
  virtual nlohmann::json summary() const { return nullptr; }
};

class BuildContext {
 public:
  virtual ~BuildContext() = default;
  virtual Index horizon() const = 0;
  /// The model being built, once it is (sets and sections are built after the model).
  virtual const ModelDefinition& model() const = 0;
  virtual const SetSpace& set_space() const = 0;
  /// Builds a nested node of the given kind through the registry.
  virtual std::shared_ptr<const Dynamics> dynamics(const JsonNode& node, const Grid& grid,
                                                   const ActionSpace& actions) = 0;
  virtual Noise noise(const JsonNode& node, Index dimension) = 0;
  virtual StateSetPtr set(const JsonNode& node) = 0;
  /// The set defined as /sets/NAME (built once; `where` is blamed if it is unknown).
  virtual StateSetPtr named_set(const std::string& name, const JsonNode& where) = 0;
  /// The leaf id of a random source (same key, same id).
  virtual Index random_source(const std::string& key) = 0;
  /// The configured section of plugin `name`; SpecError at `where` if the spec lacks it.
  virtual SectionInstance& section(const std::string& name, const JsonNode& where) = 0;
  /// The memory a built problem may use, in bytes (the build's limit; 0 if the host sets
  /// none). Sections that allocate before the memory guard runs check themselves against it.
  /// (Appended last: plugins built before it existed still call the other functions right.)
  virtual double memory_limit_bytes() const { return 0; }
};

}  // namespace reach
