// SPDX-License-Identifier: Apache-2.0
// A small reader of PRISM/Storm probability properties (docs/interchange.md):
//
//   P{max,min}=? [ a U<=k b ]   [ F<=k b ]   [ G<=k a ]   [ X a ], the unbounded [ a U b ]
//   [ F b ] [ G a ], a path formula in parentheses, and bounds P>=p, P>p, P<=p, P<p for =?.
//
// State formulas: "label", true, false, !f, f & g, f | g, (f). Errors are FileFormatErrors
// with the column (the "file" is the name given, e.g. "--property").
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "reach/core/direction.h"
#include "reach/core/types.h"
#include "reach/problem/reach_avoid_problem.h"

namespace reach {

struct StateFormula {
  enum class Kind { Label, True, False, Not, And, Or };
  Kind kind = Kind::True;
  std::string label;                   ///< Kind::Label
  std::vector<StateFormula> operands;  ///< Not: 1, And/Or: 2 or more
};

/// A bound P>=p, P>p, P<=p or P<p instead of a query.
struct ProbabilityBound {
  enum class Op { AtLeast, Above, AtMost, Below };
  Op op = Op::AtLeast;
  Real p = 0;
};

/// Whether a state's value meets the bound (the value is Pmin for >= and >, Pmax for <= and <).
bool satisfies(const ProbabilityBound& b, Real value);

struct Property {
  enum class Path { Until, Eventually, Globally, Next };
  /// Sup for Pmax=?, P<=p, P<p; Inf for Pmin=?, P>=p, P>p (PRISM's meaning on an MDP).
  Direction direction = Direction::Sup;
  std::optional<ProbabilityBound> threshold;  ///< set for P>=p [ ... ] etc.
  Path path = Path::Until;
  StateFormula left;           ///< Until: the formula that must hold before (else unused)
  StateFormula right;          ///< Until, Eventually, Next: the target; Globally: the invariant
  std::optional<Index> bound;  ///< the step bound k; nullopt = unbounded
};

Property parse_property(std::string_view text, const std::string& source = "property");

/// The property as PRISM prints it (a canonical form, for messages and export).
std::string to_string(const Property& p);
std::string to_string(const StateFormula& f);
std::string to_string(const ProbabilityBound& b);  ///< ">=0.5"

/// A state formula as a spec's set node: labels become {"type": "label"}, the connectives
/// union, intersection and complement, true and false everything and nothing.
nlohmann::json set_node(const StateFormula& f);

/// The "objective" node of a spec solving `p` (reach, reach_avoid or safety; "unbounded" when
/// the property has no bound). X f: a reach of f over one step, which next_step_problem() then
/// makes X (a spec's sets of an imported model are the same at every step).
nlohmann::json objective_node(const Property& p);

/// For X f: `problem` (built from objective_node(p)) with the target empty at step 0 and f at
/// step 1, so V_0(x) = opt_a sum_y Q(y|x,a) 1_f(y), PRISM's next. Other paths: `problem`.
std::shared_ptr<const ReachAvoidProblem> next_step_problem(
    const Property& p, std::shared_ptr<const ReachAvoidProblem> problem);

/// Every label a formula names.
void collect_labels(const StateFormula& f, std::vector<std::string>& out);

}  // namespace reach
