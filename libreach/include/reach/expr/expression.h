// SPDX-License-Identifier: Apache-2.0
// A compiled arithmetic or logical expression over named real variables, evaluated by muparser
// (https://beltoforion.de/en/muparser/): + - * / ^, sin cos tan exp log sqrt abs min max ...,
// comparisons, && ||, and the ternary `c ? a : b`. Used for nonlinear dynamics f(x, u), mode
// switching probabilities and predicate sets. `pi` and `_e` are predefined constants.
//
// Not thread-safe: evaluate() writes the variable slots. Use one Expression per thread.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "reach/core/error.h"
#include "reach/core/types.h"

namespace reach {

/// A syntax error or an unknown name in an expression; position is the 0-based character.
class ExpressionError : public Error {
 public:
  ExpressionError(const std::string& message, int position)
      : Error(ErrorCode::Spec, message), position_(position) {}
  int position() const { return position_; }

 private:
  int position_;
};

class Expression {
 public:
  /// Compiles `text` with the given variable names (values passed to evaluate() in this order).
  /// Throws ExpressionError naming the unknown name or the syntax problem. Also refused, though
  /// muparser accepts them: a NUL character, an assignment ('=', '+=' ...), the comma operator
  /// ("x, y"), and a part that is inf or NaN whatever the variables are (10^400, log(-1), x/0).
  Expression(std::string text, std::vector<std::string> variables);
  ~Expression();
  Expression(Expression&&) noexcept;
  Expression& operator=(Expression&&) noexcept;
  /// A fresh compiled copy (for another thread).
  Expression clone() const { return Expression(text_, variables_); }

  Real evaluate(std::span<const Real> values) const;
  /// Bounds of the expression over the box lo[i] <= v_i <= hi[i] (variables in their order):
  /// out.first <= value(v) <= out.second for every v in the box, by interval arithmetic over the
  /// compiled expression, rounded outward (docs/bounds.md). Comparisons, && and || give [0, 0],
  /// [1, 1] or [0, 1]; the ternary takes the hull of both branches where its condition is not
  /// decided. The ends may be infinite (a division by an interval holding 0). Throws
  /// UnsupportedError if the expression is not defined over the whole box (the log of a range
  /// reaching 0) or uses a function without an interval form.
  std::pair<Real, Real> bounds(std::span<const Real> lo, std::span<const Real> hi) const;
  const std::string& text() const { return text_; }
  const std::vector<std::string>& variables() const { return variables_; }
  /// True if the expression refers to variable `name`.
  bool uses(const std::string& name) const;

 private:
  struct Impl;
  std::string text_;
  std::vector<std::string> variables_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace reach
