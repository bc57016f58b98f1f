// SPDX-License-Identifier: Apache-2.0
#include "reach/expr/expression.h"

#include <utility>

#include "expression_impl.h"

namespace reach {

Expression::Expression(std::string text, std::vector<std::string> variables)
    : text_(std::move(text)), variables_(std::move(variables)), impl_(std::make_unique<Impl>()) {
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
