// SPDX-License-Identifier: Apache-2.0
// Expression::bounds: the compiled expression (muparser's reverse-Polish bytecode) evaluated
// over intervals instead of numbers. Reading the bytecode, rather than parsing the text again,
// keeps one grammar: whatever muparser accepts and folds is what is bounded.
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "expression_impl.h"
#include "interval.h"

namespace reach {

namespace {

namespace bi = boost::numeric;

Interval hull(const Interval& a, const Interval& b) {
  return bi::hull(a, b);
}

const Interval kTruth(1.0, 1.0), kFalsehood(0.0, 0.0), kEither(0.0, 1.0);

Interval truth(bool certainly_true, bool certainly_false) {
  return certainly_true ? kTruth : (certainly_false ? kFalsehood : kEither);
}

bool excludes_zero(const Interval& x) {
  return x.lower() > 0 || x.upper() < 0;
}
bool is_zero(const Interval& x) {
  return x.lower() == 0 && x.upper() == 0;
}

// ln 10 and ln 2 as intervals (the nearest doubles widened by one ulp each way).
Interval ln_of(Real v) {
  return Interval(std::nextafter(std::log(v), 0.0), std::nextafter(std::log(v), 10.0));
}

// A comparison of two intervals: certainly true, certainly false, or either.
Interval compare(mu::ECmdCode op, const Interval& a, const Interval& b) {
  switch (op) {
    case mu::cmLT:
      return truth(a.upper() < b.lower(), a.lower() >= b.upper());
    case mu::cmGT:
      return truth(a.lower() > b.upper(), a.upper() <= b.lower());
    case mu::cmLE:
      return truth(a.upper() <= b.lower(), a.lower() > b.upper());
    case mu::cmGE:
      return truth(a.lower() >= b.upper(), a.upper() < b.lower());
    case mu::cmEQ: {
      const bool same_point =
          a.lower() == a.upper() && b.lower() == b.upper() && a.lower() == b.lower();
      return truth(same_point, a.upper() < b.lower() || b.upper() < a.lower());
    }
    case mu::cmNEQ: {
      const bool same_point =
          a.lower() == a.upper() && b.lower() == b.upper() && a.lower() == b.lower();
      return truth(a.upper() < b.lower() || b.upper() < a.lower(), same_point);
    }
    case mu::cmLAND:
      return truth(excludes_zero(a) && excludes_zero(b), is_zero(a) || is_zero(b));
    case mu::cmLOR:
      return truth(excludes_zero(a) || excludes_zero(b), is_zero(a) && is_zero(b));
    default:
      break;
  }
  return kEither;
}

class IntervalEvaluator {
 public:
  IntervalEvaluator(const Expression& e, const std::map<void*, std::string>& names,
                    const double* slots, std::span<const Real> lo, std::span<const Real> hi)
      : expr_(e), slots_(slots), lo_(lo), hi_(hi), names_(names) {}

  Interval run(const mu::SToken* code, std::size_t size) {
    std::vector<Interval> stack;
    evaluate(code, 0, size, stack);
    if (stack.empty()) refuse("the expression produced no value");
    return stack.back();
  }

 private:
  [[noreturn]] void refuse(const std::string& why) const {
    throw UnsupportedError("cannot bound \"" + expr_.text() + "\" over a box: " + why);
  }

  Interval variable(const double* ptr) const {
    const auto i = static_cast<std::size_t>(ptr - slots_);
    if (ptr < slots_ || i >= lo_.size()) refuse("it reads a variable that is not an input");
    if (!(lo_[i] <= hi_[i])) refuse("an empty or NaN range for " + expr_.variables()[i]);
    return Interval(lo_[i], hi_[i]);
  }

  static Interval pop(std::vector<Interval>& s) {
    Interval x = s.back();
    s.pop_back();
    return x;
  }

  void binary(mu::ECmdCode op, std::vector<Interval>& s) const {
    const Interval b = pop(s), a = pop(s);
    switch (op) {
      case mu::cmADD:
        s.push_back(a + b);
        return;
      case mu::cmSUB:
        s.push_back(a - b);
        return;
      case mu::cmMUL:
        s.push_back(a * b);
        return;
      case mu::cmDIV:
        // Boost's division by an interval holding 0 is the whole line: sound, and the
        // caller sees infinite ends.
        s.push_back(bi::zero_in(b) ? Interval::whole() : a / b);
        return;
      case mu::cmPOW:
        s.push_back(power(a, b));
        return;
      default:
        s.push_back(compare(op, a, b));
        return;
    }
  }

  Interval power(const Interval& a, const Interval& b) const {
    if (b.lower() == b.upper() && b.lower() == std::floor(b.lower()) &&
        std::abs(b.lower()) < 1024) {
      const int n = static_cast<int>(b.lower());
      if (n < 0 && bi::zero_in(a)) return Interval::whole();
      return bi::pow(a, n);
    }
    if (a.lower() <= 0) refuse("a non-integer power of a range reaching 0 or below");
    return bi::exp(b * bi::log(a));
  }

  void require(bool ok, const std::string& function, const char* domain) const {
    if (!ok) refuse(function + " of a range outside " + domain);
  }

  Interval unary(const std::string& f, const Interval& x) const {
    if (f == "abs") return bi::abs(x);
    if (f == "sqrt") return require(x.lower() >= 0, f, "[0, inf)"), bi::sqrt(x);
    if (f == "exp") return bi::exp(x);
    if (f == "ln" || f == "log") return require(x.lower() > 0, f, "(0, inf)"), bi::log(x);
    if (f == "log10") return require(x.lower() > 0, f, "(0, inf)"), bi::log(x) / ln_of(10);
    if (f == "log2") return require(x.lower() > 0, f, "(0, inf)"), bi::log(x) / ln_of(2);
    if (f == "sin") return bi::sin(x);
    if (f == "cos") return bi::cos(x);
    if (f == "tan") return bi::tan(x);  // the whole line across a pole
    if (f == "asin") return require(x.lower() >= -1 && x.upper() <= 1, f, "[-1, 1]"), bi::asin(x);
    if (f == "acos") return require(x.lower() >= -1 && x.upper() <= 1, f, "[-1, 1]"), bi::acos(x);
    if (f == "atan") return bi::atan(x);
    if (f == "sinh") return bi::sinh(x);
    if (f == "cosh") return bi::cosh(x);
    if (f == "tanh") return bi::tanh(x);
    if (f == "asinh") return bi::asinh(x);
    if (f == "acosh") return require(x.lower() >= 1, f, "[1, inf)"), bi::acosh(x);
    if (f == "atanh") return require(x.lower() > -1 && x.upper() < 1, f, "(-1, 1)"), bi::atanh(x);
    if (f == "sign" || f == "rint") {
      // Both are monotone steps: the range is spanned by the ends' values.
      const Real a = f == "sign" ? (x.lower() > 0) - (x.lower() < 0) : std::rint(x.lower());
      const Real b = f == "sign" ? (x.upper() > 0) - (x.upper() < 0) : std::rint(x.upper());
      return Interval(a, b);
    }
    refuse("the function " + f + " has no interval form");
  }

  void function(const mu::SToken& tok, std::vector<Interval>& s) const {
    const auto it = names_.find(reinterpret_cast<void*>(tok.Fun.cb._pRawFun));
    const int argc = tok.Fun.argc;
    if (it == names_.end()) {
      // Not a named function: muparser's infix sign operators. Tell them apart by probing.
      if (argc != 1) refuse("an operator without an interval form");
      const Real probe = tok.Fun.cb.call_fun<1>(2.0);
      if (probe == -2.0)
        s.back() = -s.back();
      else if (probe != 2.0)
        refuse("an operator without an interval form");
      return;
    }
    const std::string& f = it->second;
    if (argc == 1) {
      s.back() = unary(f, s.back());
      return;
    }
    if (f == "atan2") {
      s.pop_back();
      s.pop_back();
      const Real pi_up = std::nextafter(std::numbers::pi, 4.0);
      s.push_back(Interval(-pi_up, pi_up));  // the whole range: sound, rarely tight
      return;
    }
    const auto n = static_cast<std::size_t>(argc < 0 ? -argc : argc);
    if (s.size() < n) refuse("malformed bytecode");
    std::vector<Interval> args(s.end() - static_cast<std::ptrdiff_t>(n), s.end());
    s.resize(s.size() - n);
    Interval out = args.front();
    for (std::size_t k = 1; k < n; ++k) {
      if (f == "min")
        out = bi::min(out, args[k]);
      else if (f == "max")
        out = bi::max(out, args[k]);
      else if (f == "sum" || f == "avg")
        out = out + args[k];
      else
        refuse("the function " + f + " has no interval form");
    }
    if (f == "avg") out = out / point_interval(static_cast<Real>(n));
    s.push_back(out);
  }

  // Evaluates tokens [begin, end) onto the stack. A ternary whose condition is undecided over
  // the box evaluates both branches and keeps their hull.
  void evaluate(const mu::SToken* code, std::size_t begin, std::size_t end,
                std::vector<Interval>& s) const {
    for (std::size_t i = begin; i < end; ++i) {
      const mu::SToken& tok = code[i];
      switch (tok.Cmd) {
        case mu::cmVAL:
          s.push_back(point_interval(tok.Val.data2));
          break;
        case mu::cmVAR:
          s.push_back(variable(tok.Val.ptr));
          break;
        case mu::cmVARPOW2:
          s.push_back(bi::square(variable(tok.Val.ptr)));
          break;
        case mu::cmVARPOW3:
          s.push_back(bi::pow(variable(tok.Val.ptr), 3));
          break;
        case mu::cmVARPOW4:
          s.push_back(bi::pow(variable(tok.Val.ptr), 4));
          break;
        case mu::cmVARMUL:
          s.push_back(variable(tok.Val.ptr) * point_interval(tok.Val.data) +
                      point_interval(tok.Val.data2));
          break;
        case mu::cmLE:
        case mu::cmGE:
        case mu::cmNEQ:
        case mu::cmEQ:
        case mu::cmLT:
        case mu::cmGT:
        case mu::cmADD:
        case mu::cmSUB:
        case mu::cmMUL:
        case mu::cmDIV:
        case mu::cmPOW:
        case mu::cmLAND:
        case mu::cmLOR:
          if (s.size() < 2) refuse("malformed bytecode");
          binary(tok.Cmd, s);
          break;
        case mu::cmFUNC:
          if (s.empty() && tok.Fun.argc != 0) refuse("malformed bytecode");
          function(tok, s);
          break;
        case mu::cmIF: {
          const std::size_t at_else = i + static_cast<std::size_t>(tok.Oprt.offset);
          const std::size_t at_endif =
              at_else + static_cast<std::size_t>(code[at_else].Oprt.offset);
          const Interval c = pop(s);
          if (excludes_zero(c)) {
            evaluate(code, i + 1, at_else, s);
          } else if (is_zero(c)) {
            evaluate(code, at_else + 1, at_endif, s);
          } else {
            evaluate(code, i + 1, at_else, s);
            const Interval then_value = pop(s);
            evaluate(code, at_else + 1, at_endif, s);
            s.back() = hull(then_value, s.back());
          }
          i = at_endif;
          break;
        }
        case mu::cmENDIF:
          break;
        case mu::cmEND:
          return;
        default:
          refuse("an operation without an interval form");
      }
    }
  }

  const Expression& expr_;
  const double* slots_;
  std::span<const Real> lo_, hi_;
  const std::map<void*, std::string>& names_;
};

}  // namespace

std::pair<Real, Real> Expression::bounds(std::span<const Real> lo, std::span<const Real> hi) const {
  REACH_THROW_UNLESS(lo.size() == variables_.size() && hi.size() == variables_.size(), ModelError,
                     "bounds of \"" << text_ << "\": " << lo.size() << " and " << hi.size()
                                    << " ends for " << variables_.size() << " variables");
  const mu::ParserByteCode& code = impl_->parser.GetByteCode();
  if (impl_->function_names.empty())
    for (const auto& [name, callback] : impl_->parser.GetFunDef())
      impl_->function_names[callback.GetAddr()] = name;
  IntervalEvaluator evaluator(*this, impl_->function_names, impl_->slots.get(), lo, hi);
  const Interval r = evaluator.run(code.GetBase(), code.GetSize());
  if (std::isnan(r.lower()) || std::isnan(r.upper()))
    throw UnsupportedError("cannot bound \"" + text_ + "\" over a box: the bound is NaN");
  return {r.lower(), r.upper()};
}

}  // namespace reach
