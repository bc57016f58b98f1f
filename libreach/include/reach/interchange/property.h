// SPDX-License-Identifier: Apache-2.0
// A small reader of PRISM/Storm probability properties (docs/interchange.md):
//
//   P{max,min}=? [ a U<=k b ]   [ F<=k b ]   [ G<=k a ]   and the unbounded  [ a U b ] [ F b ] [ G
//   a ]
//
// State formulas: "label", true, false, !f, f & g, f | g, (f). Errors are FileFormatErrors
// with the column (the "file" is the name given, e.g. "--property").
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "reach/core/direction.h"
#include "reach/core/types.h"

namespace reach {

struct StateFormula {
  enum class Kind { Label, True, False, Not, And, Or };
  Kind kind = Kind::True;
  std::string label;                   ///< Kind::Label
  std::vector<StateFormula> operands;  ///< Not: 1, And/Or: 2 or more
};

struct Property {
  enum class Path { Until, Eventually, Globally };
  Direction direction = Direction::Sup;
  Path path = Path::Until;
  StateFormula left;           ///< Until: the formula that must hold before (else unused)
  StateFormula right;          ///< Until, Eventually: the target; Globally: the invariant
  std::optional<Index> bound;  ///< the step bound k; nullopt = unbounded
};

Property parse_property(std::string_view text, const std::string& source = "property");

/// The property as PRISM prints it (a canonical form, for messages and export).
std::string to_string(const Property& p);
std::string to_string(const StateFormula& f);

/// A state formula as a spec's set node: labels become {"type": "label"}, the connectives
/// union, intersection and complement, true and false everything and nothing.
nlohmann::json set_node(const StateFormula& f);

/// The "objective" node of a spec solving `p` (reach, reach_avoid or safety; "unbounded" when
/// the property has no bound).
nlohmann::json objective_node(const Property& p);

/// Every label a formula names.
void collect_labels(const StateFormula& f, std::vector<std::string>& out);

}  // namespace reach
