// SPDX-License-Identifier: Apache-2.0
#include "reach/expr/expression.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "expression_impl.h"

namespace reach {

namespace {

// The text as it may be printed: control characters (a NUL above all) as \uXXXX.
std::string printable(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (static_cast<unsigned char>(c) < 0x20 && c != '\t') {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
      out += buf;
    } else {
      out += c;
    }
  }
  return out;
}

[[noreturn]] void refuse(const std::string& text, const std::string& why, int position) {
  throw ExpressionError("invalid expression \"" + printable(text) + "\": " + why, position);
}

// What muparser accepts but means otherwise than a reader of the spec would think (issue 30):
// it stops at a NUL, '=' (and "+=" ...) assigns to the variable, and "a, b" is two expressions of
// which only the last is used. Checked on the text so that the message gives the position.
void refuse_silent_meanings(const std::string& text) {
  if (const auto nul = text.find('\0'); nul != std::string::npos)
    refuse(text,
           "a NUL character at position " + std::to_string(nul) +
               " (muparser would ignore everything after it)",
           static_cast<int>(nul));
  int depth = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    const char next = i + 1 < text.size() ? text[i + 1] : '\0';
    if (c == '(') ++depth;
    if (c == ')') --depth;
    if (c == ',' && depth <= 0)
      refuse(text,
             "the comma at position " + std::to_string(i) +
                 " separates two expressions, of which only the last would be used (a comma "
                 "belongs between a function's arguments, as in min(x, y))",
             static_cast<int>(i));
    if ((c == '<' || c == '>' || c == '!' || c == '=') && next == '=') {
      ++i;  // a comparison: <=, >=, !=, ==
      continue;
    }
    const bool compound = next == '=' && std::string_view("+-*/^").find(c) != std::string::npos;
    if (c == '=' || compound)
      refuse(text,
             "'" + std::string(compound ? std::string{c, '='} : "=") + "' at position " +
                 std::to_string(i) +
                 " is an assignment, which would overwrite the variable (compare with '==')",
             static_cast<int>(i));
  }
}

// Parts of the compiled expression that are non-finite whatever the variables are: muparser
// folds constant subexpressions (10^400 to inf, log(-1) to NaN), so they appear as constants,
// or as the factor and offset of its "x*a + b" token; and a division whose divisor is the
// constant 0. `reach check` evaluates no dynamics at the cells, so this is where it sees them.
void refuse_non_finite_parts(const std::string& text, const mu::ParserByteCode& code) {
  const mu::SToken* tok = code.GetBase();
  const auto what = [](double v) { return std::string(std::isnan(v) ? "NaN" : "inf"); };
  for (std::size_t i = 0; i < code.GetSize(); ++i) {
    std::vector<double> constants;
    if (tok[i].Cmd == mu::cmVAL) constants = {tok[i].Val.data2};
    if (tok[i].Cmd == mu::cmVARMUL) constants = {tok[i].Val.data, tok[i].Val.data2};
    for (const double v : constants)
      if (!std::isfinite(v))
        refuse(text,
               "a constant part is " + what(v) +
                   " (an overflow, a division by zero, or a function outside its domain such "
                   "as log(-1) or sqrt(-1))",
               -1);
    if (tok[i].Cmd == mu::cmDIV && i > 0 && tok[i - 1].Cmd == mu::cmVAL &&
        tok[i - 1].Val.data2 == 0)
      refuse(text, "a division by zero", -1);
  }
}

}  // namespace

Expression::Expression(std::string text, std::vector<std::string> variables)
    : text_(std::move(text)), variables_(std::move(variables)), impl_(std::make_unique<Impl>()) {
  refuse_silent_meanings(text_);
  impl_->slots = std::make_unique<double[]>(variables_.size() + 1);
  try {
    for (std::size_t i = 0; i < variables_.size(); ++i)
      impl_->parser.DefineVar(variables_[i], &impl_->slots[i]);
    impl_->parser.SetExpr(text_);
    impl_->parser.Eval();  // forces compilation so errors surface here, not in a sweep
  } catch (const mu::Parser::exception_type& e) {
    std::string known;
    for (const auto& v : variables_)
      known += (known.empty() ? "" : ", ") + v;
    if (e.GetCode() == mu::ecUNASSIGNABLE_TOKEN)
      throw ExpressionError("unknown name '" + e.GetToken() + "' in expression \"" + text_ +
                                "\" at position " + std::to_string(e.GetPos()) +
                                " (variables here: " + (known.empty() ? "none" : known) + ")",
                            e.GetPos());
    throw ExpressionError("invalid expression \"" + text_ + "\": " + e.GetMsg(), e.GetPos());
  }
  // The text checks above find these with a position; the compiled form is the authority.
  if (impl_->parser.GetNumResults() > 1) refuse(text_, "more than one result (a comma)", -1);
  const mu::ParserByteCode& code = impl_->parser.GetByteCode();
  for (std::size_t i = 0; i < code.GetSize(); ++i)
    if (code.GetBase()[i].Cmd == mu::cmASSIGN) refuse(text_, "an assignment", -1);
  refuse_non_finite_parts(text_, code);
}

Expression::~Expression() = default;
Expression::Expression(Expression&&) noexcept = default;
Expression& Expression::operator=(Expression&&) noexcept = default;

bool Expression::uses(const std::string& name) const {
  const auto& used = impl_->parser.GetUsedVar();
  return used.find(name) != used.end();
}

Real Expression::evaluate(std::span<const Real> values) const {
  for (std::size_t i = 0; i < variables_.size(); ++i)
    impl_->slots[i] = values[i];
  try {
    return impl_->parser.Eval();
  } catch (const mu::Parser::exception_type& e) {
    throw ExpressionError("evaluating \"" + text_ + "\": " + e.GetMsg(), e.GetPos());
  }
}

}  // namespace reach
