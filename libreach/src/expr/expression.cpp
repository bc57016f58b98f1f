// SPDX-License-Identifier: Apache-2.0
#include "reach/expr/expression.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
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

// A numeric literal at i (not part of a name such as x1e400): its end, else npos.
std::size_t literal_end(const std::string& text, std::size_t i) {
  const auto digit = [&](std::size_t k) {
    return k < text.size() && std::isdigit(static_cast<unsigned char>(text[k]));
  };
  const bool starts = digit(i) || (text[i] == '.' && digit(i + 1));
  const char before = i > 0 ? text[i - 1] : ' ';
  if (!starts || std::isalnum(static_cast<unsigned char>(before)) || before == '_' || before == '.')
    return std::string::npos;
  std::size_t j = i;
  while (digit(j) || (j < text.size() && text[j] == '.'))
    ++j;
  if (j < text.size() && (text[j] == 'e' || text[j] == 'E')) {
    std::size_t k = j + 1;
    if (k < text.size() && (text[k] == '+' || text[k] == '-')) ++k;
    if (digit(k)) {
      j = k;
      while (digit(j))
        ++j;
    }
  }
  return j;
}

// muparser cannot read a number outside a double: it calls 1e400 an unknown name, and 1e+400 the
// name "1e". One below the smallest subnormal it reads as 0. Both are refused with the number.
void refuse_unrepresentable_numbers(const std::string& text) {
  for (std::size_t i = 0; i < text.size(); ++i) {
    const std::size_t end = literal_end(text, i);
    if (end == std::string::npos) continue;
    const std::string literal = text.substr(i, end - i);
    double v = 0;
    const auto r = std::from_chars(literal.data(), literal.data() + literal.size(), v);
    if (r.ec == std::errc::result_out_of_range) {
      // Out of range either way: the decimal exponent of the first significant digit says which.
      const std::size_t e = literal.find_first_of("eE");
      const std::string mantissa = literal.substr(0, e);
      long exponent =
          e == std::string::npos ? 0 : std::strtol(literal.c_str() + e + 1, nullptr, 10);
      const std::size_t point = std::min(mantissa.find('.'), mantissa.size());
      const std::size_t first = mantissa.find_first_of("123456789");
      exponent +=
          first < point ? static_cast<long>(point - first - 1) : -static_cast<long>(first - point);
      const std::string where = "the number '" + literal + "' at position " + std::to_string(i);
      if (exponent > 0)
        refuse(text, where + " overflows a double (the largest is about 1.8e308)",
               static_cast<int>(i));
      refuse(text,
             where +
                 " is below the smallest double (about 4.9e-324) and would be read as 0 (write "
                 "0 if that is meant)",
             static_cast<int>(i));
    }
    i = end - 1;
  }
}

// An operator at the end with no operand after it: muparser says "Internal error" for a sign
// there ("T++", "T+-", "-"), which names neither the operator nor its position.
void refuse_dangling_operator(const std::string& text) {
  const std::size_t last = text.find_last_not_of(" \t\n\r");
  if (last == std::string::npos) return;
  const char c = text[last];
  if (std::string_view("+-*/^<>=!&|?:").find(c) == std::string_view::npos) return;
  refuse(text,
         "'" + std::string(1, c) + "' at position " + std::to_string(last) +
             " has no operand after it" +
             (c == '+' || c == '-' ? " (there is no ++ or -- operator: add 1 with + 1)" : ""),
         static_cast<int>(last));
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
  refuse_unrepresentable_numbers(text_);
  refuse_dangling_operator(text_);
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
