// SPDX-License-Identifier: Apache-2.0
// The property reader (io/property.h): a recursive-descent parser over one line.
#include "reach/interchange/property.h"

#include <cctype>
#include <charconv>

#include "reach/core/error.h"

namespace reach {

namespace {

class Parser {
 public:
  Parser(std::string_view text, const std::string& source) : s_(text), source_(source) {}

  Property property() {
    Property p;
    skip();
    const std::size_t at = i_;
    std::string word = identifier();
    refuse_other_queries(word, at);
    if (word == "Pmax" || word == "Pmin") {
      p.direction = word == "Pmax" ? Direction::Sup : Direction::Inf;
      expect('=', "'=' after " + word);
      expect('?', "'?' after " + word + "=");
    } else if (word == "P") {
      p.threshold = threshold();
      // PRISM on an MDP: P>=p holds where Pmin >= p, P<=p where Pmax <= p.
      const auto op = p.threshold->op;
      p.direction = op == ProbabilityBound::Op::AtLeast || op == ProbabilityBound::Op::Above
                        ? Direction::Inf
                        : Direction::Sup;
    } else {
      fail(at, "expected Pmax=?, Pmin=? or P with a bound, got '" +
                   (word.empty() ? rest_word() : word) + "'");
    }
    expect('[', "'[' opening the path formula");
    path(p);
    refuse_nested_until();
    expect(']', "']' closing the path formula");
    skip();
    if (i_ < s_.size()) fail(i_, "unexpected '" + rest_word() + "' after the property");
    return p;
  }

 private:
  [[noreturn]] void fail(std::size_t at, const std::string& message) const {
    throw FileFormatError(source_, 1, static_cast<Index>(at) + 1, message);
  }
  void skip() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_])))
      ++i_;
  }
  std::string rest_word() const {
    std::size_t j = i_;
    while (j < s_.size() && !std::isspace(static_cast<unsigned char>(s_[j])))
      ++j;
    return j > i_ ? std::string(s_.substr(i_, j - i_)) : std::string("the end");
  }
  std::string peek_identifier() const {
    std::size_t j = i_;
    while (j < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[j])) || s_[j] == '_'))
      ++j;
    return std::string(s_.substr(i_, j - i_));
  }
  std::string identifier() {
    skip();
    std::string w = peek_identifier();
    i_ += w.size();
    return w;
  }
  void expect(char c, const std::string& what) {
    skip();
    if (i_ >= s_.size() || s_[i_] != c)
      fail(i_, "expected " + what + ", got '" + rest_word() + "'");
    ++i_;
  }
  void refuse_other_queries(const std::string& word, std::size_t at) const {
    if (word == "R")
      fail(at,
           "reward properties (R=? [ ... ]) are not supported: libreach computes "
           "probabilities (Pmax=?, Pmin=?, P>=p)");
    if (word == "filter")
      fail(at,
           "filter(...) is not supported: give the P property alone (V_0 is printed at the "
           "states labelled init)");
    if (word == "multi")
      fail(at, "multi-objective queries (multi(...)) are not supported: give one P property");
    if (word == "S") fail(at, "steady-state properties (S=? [ ... ]) are not supported");
  }
  static bool temporal(const std::string& w) {
    return w == "F" || w == "G" || w == "X" || w == "U";
  }
  // PRISM allows LTL (X X a, F G a) and PCTL's nested P>=p [ ... ]; libreach has one P with
  // one operator over state formulas, so name what is missing rather than "expected a label".
  [[noreturn]] void nested(std::size_t at, const std::string& w) const {
    if (w == "P" || w == "Pmax" || w == "Pmin")
      fail(at,
           "nested P operators are not supported: libreach takes one P operator at the top, "
           "and the formulas inside its [ ... ] are state formulas (\"label\", true, false, !, "
           "&, |). PRISM's PCTL allows P>=p [ ... ] there: solve that property alone (it prints "
           "the states that satisfy it), label those states in the .lab file and name the label");
    fail(at,
         "nested temporal operators (LTL) are not supported: the path formula has one F, G, "
         "X or U, and its operands are state formulas (\"label\", true, false, !, &, |), "
         "got '" +
             w + "' inside it");
  }
  // A U after a complete operand: "F a U b" or "(a U b)" inside a state formula.
  void refuse_nested_until() {
    skip();
    if (peek_identifier() == "U") nested(i_, "U");
  }
  ProbabilityBound threshold() {
    skip();
    if (i_ < s_.size() && s_[i_] == '=')
      fail(i_, "P=? needs Pmax=? or Pmin=? on an MDP (PRISM refuses it too), or a bound P>=p");
    ProbabilityBound b;
    const auto take = [&](const char* op) {
      const std::size_t n = std::char_traits<char>::length(op);
      if (s_.substr(i_, n) != op) return false;
      i_ += n;
      return true;
    };
    if (take(">="))
      b.op = ProbabilityBound::Op::AtLeast;
    else if (take(">"))
      b.op = ProbabilityBound::Op::Above;
    else if (take("<="))
      b.op = ProbabilityBound::Op::AtMost;
    else if (take("<"))
      b.op = ProbabilityBound::Op::Below;
    else
      fail(i_, "expected =?, >=, >, <= or < after P, got '" + rest_word() + "'");
    skip();
    const std::size_t at = i_;
    auto r = std::from_chars(s_.data() + i_, s_.data() + s_.size(), b.p);
    if (r.ec != std::errc() || !(b.p >= 0 && b.p <= 1))
      fail(at, "expected a probability in [0, 1], got '" + rest_word() + "'");
    i_ = static_cast<std::size_t>(r.ptr - s_.data());
    return b;
  }
  // One level of '(' or '!' more: each is a few stack frames, and 10^4 of them overflowed the
  // stack (issue 30).
  void enter() {
    if (depth_ == kMaxNesting)
      fail(i_, "more than " + std::to_string(kMaxNesting) +
                   " levels of nesting ('(' and '!'); write the formula flatter");
    ++depth_;
  }
  // Whether the '(' at i_ opens a path formula: a bare F, G, X or U stands in its group. A
  // state formula has none (labels are quoted), so this tells (F "a") from ("a" | "b") U "c".
  bool parenthesized_path() const {
    int depth = 0;
    for (std::size_t j = i_; j < s_.size(); ++j) {
      const char c = s_[j];
      if (c == '"') {
        j = s_.find('"', j + 1);
        if (j == std::string_view::npos) return false;
      } else if (c == '(') {
        ++depth;
      } else if (c == ')') {
        if (--depth == 0) return false;
      } else if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
        std::size_t e = j;
        while (e < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[e])) || s_[e] == '_'))
          ++e;
        const std::string_view w = s_.substr(j, e - j);
        if (w == "F" || w == "G" || w == "X" || w == "U") return true;
        j = e - 1;
      }
    }
    return false;
  }
  void path(Property& p) {
    skip();
    if (i_ < s_.size() && s_[i_] == '(' && parenthesized_path()) {
      enter();
      ++i_;
      path(p);
      expect(')', "')' closing the path formula");
      --depth_;
      return;
    }
    const std::string op = peek_identifier();
    if (op == "F" || op == "G") {
      identifier();
      p.path = op == "F" ? Property::Path::Eventually : Property::Path::Globally;
      p.bound = bound();
      p.right = formula();
    } else if (op == "X") {
      identifier();
      p.path = Property::Path::Next;
      p.right = formula();
    } else {
      p.left = formula();
      skip();
      const std::size_t u_at = i_;
      if (identifier() != "U")
        fail(u_at, "expected U (until) after the first state formula, or F, G or X before it");
      p.path = Property::Path::Until;
      p.bound = bound();
      p.right = formula();
    }
  }
  std::optional<Index> bound() {
    skip();
    if (i_ >= s_.size() || s_[i_] != '<') return std::nullopt;
    ++i_;
    bool strict = true;
    if (i_ < s_.size() && s_[i_] == '=') {
      strict = false;
      ++i_;
    }
    skip();
    const std::size_t at = i_;
    Index k = -1;
    auto r = std::from_chars(s_.data() + i_, s_.data() + s_.size(), k);
    if (r.ec != std::errc() || k < 0)
      fail(at, "expected a step bound (a non-negative integer), got '" + rest_word() + "'");
    i_ = static_cast<std::size_t>(r.ptr - s_.data());
    if (strict && k == 0) fail(at, "the bound <0 admits no step");
    const Index bound = strict ? k - 1 : k;
    if (bound > 1'000'000) fail(at, "a step bound above 10^6");
    return bound;
  }
  StateFormula formula() {
    StateFormula left = conjunction();
    skip();
    if (i_ < s_.size() && s_[i_] == '|') {
      StateFormula f{StateFormula::Kind::Or, {}, {std::move(left)}};
      while (skip(), i_ < s_.size() && s_[i_] == '|') {
        ++i_;
        f.operands.push_back(conjunction());
      }
      return f;
    }
    return left;
  }
  StateFormula conjunction() {
    StateFormula left = unary();
    skip();
    if (i_ < s_.size() && s_[i_] == '&') {
      StateFormula f{StateFormula::Kind::And, {}, {std::move(left)}};
      while (skip(), i_ < s_.size() && s_[i_] == '&') {
        ++i_;
        f.operands.push_back(unary());
      }
      return f;
    }
    return left;
  }
  StateFormula unary() {
    skip();
    if (i_ >= s_.size()) fail(i_, "expected a state formula, got the end");
    const char c = s_[i_];
    if (c == '!' || c == '(') {
      enter();
      ++i_;
      StateFormula f = c == '!' ? StateFormula{StateFormula::Kind::Not, {}, {unary()}} : formula();
      if (c == '(') {
        refuse_nested_until();
        expect(')', "')'");
      }
      --depth_;
      return f;
    }
    if (c == '"') {
      const std::size_t at = i_;
      const auto close = s_.find('"', i_ + 1);
      if (close == std::string_view::npos) fail(at, "a label's closing '\"' is missing");
      std::string name(s_.substr(i_ + 1, close - i_ - 1));
      if (name.empty()) fail(at, "an empty label name");
      i_ = close + 1;
      return StateFormula{StateFormula::Kind::Label, std::move(name), {}};
    }
    const std::size_t at = i_;
    const std::string w = identifier();
    if (w == "true") return StateFormula{StateFormula::Kind::True, {}, {}};
    if (w == "false") return StateFormula{StateFormula::Kind::False, {}, {}};
    if (temporal(w) || w == "P" || w == "Pmax" || w == "Pmin") nested(at, w);
    fail(at, "expected a state formula (\"label\", true, false, !, (...)), got '" +
                 (w.empty() ? rest_word() : w) + "'" +
                 (w.empty() ? "" : " (labels are written in double quotes)"));
  }

  static constexpr int kMaxNesting = 100;
  std::string_view s_;
  std::string source_;
  std::size_t i_ = 0;
  int depth_ = 0;
};

}  // namespace

Property parse_property(std::string_view text, const std::string& source) {
  return Parser(text, source).property();
}

std::string to_string(const StateFormula& f) {
  switch (f.kind) {
    case StateFormula::Kind::Label:
      return "\"" + f.label + "\"";
    case StateFormula::Kind::True:
      return "true";
    case StateFormula::Kind::False:
      return "false";
    case StateFormula::Kind::Not: {
      const auto& o = f.operands.front();
      const bool atomic = o.kind == StateFormula::Kind::Label ||
                          o.kind == StateFormula::Kind::True ||
                          o.kind == StateFormula::Kind::False || o.kind == StateFormula::Kind::Not;
      return "!" + (atomic ? to_string(o) : "(" + to_string(o) + ")");
    }
    case StateFormula::Kind::And:
    case StateFormula::Kind::Or: {
      std::string out = "(";
      for (std::size_t i = 0; i < f.operands.size(); ++i)
        out += (i ? (f.kind == StateFormula::Kind::And ? " & " : " | ") : "") +
               to_string(f.operands[i]);
      return out + ")";
    }
  }
  return {};
}

bool satisfies(const ProbabilityBound& b, Real value) {
  switch (b.op) {
    case ProbabilityBound::Op::AtLeast:
      return value >= b.p;
    case ProbabilityBound::Op::Above:
      return value > b.p;
    case ProbabilityBound::Op::AtMost:
      return value <= b.p;
    case ProbabilityBound::Op::Below:
      return value < b.p;
  }
  return false;
}

std::string to_string(const ProbabilityBound& b) {
  static constexpr const char* kOps[] = {">=", ">", "<=", "<"};
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, b.p);
  return kOps[static_cast<int>(b.op)] + std::string(buf, r.ptr);
}

std::string to_string(const Property& p) {
  std::string out = p.threshold                     ? "P" + to_string(*p.threshold) + " [ "
                    : p.direction == Direction::Sup ? "Pmax=? [ "
                                                    : "Pmin=? [ ";
  const std::string bound = p.bound ? "<=" + std::to_string(*p.bound) : "";
  switch (p.path) {
    case Property::Path::Until:
      out += to_string(p.left) + " U" + bound + " " + to_string(p.right);
      break;
    case Property::Path::Eventually:
      out += "F" + bound + " " + to_string(p.right);
      break;
    case Property::Path::Globally:
      out += "G" + bound + " " + to_string(p.right);
      break;
    case Property::Path::Next:
      out += "X " + to_string(p.right);
      break;
  }
  return out + " ]";
}

nlohmann::json set_node(const StateFormula& f) {
  switch (f.kind) {
    case StateFormula::Kind::Label:
      return {{"type", "label"}, {"label", f.label}};
    case StateFormula::Kind::True:
      return {{"type", "everything"}};
    case StateFormula::Kind::False:
      return {{"type", "nothing"}};
    case StateFormula::Kind::Not:
      return {{"type", "complement"}, {"of", set_node(f.operands[0])}};
    case StateFormula::Kind::And:
    case StateFormula::Kind::Or: {
      nlohmann::json of = nlohmann::json::array();
      for (const auto& o : f.operands)
        of.push_back(set_node(o));
      return {{"type", f.kind == StateFormula::Kind::And ? "intersection" : "union"}, {"of", of}};
    }
  }
  return nullptr;
}

nlohmann::json objective_node(const Property& p) {
  nlohmann::json o;
  o["optimize"] = p.direction == Direction::Sup ? "max" : "min";
  if (p.bound || p.path == Property::Path::Next)
    o["horizon"] = p.bound ? *p.bound : 1;
  else
    o["horizon"] = "unbounded";
  switch (p.path) {
    case Property::Path::Until:
      if (p.left.kind == StateFormula::Kind::True) {
        o["type"] = "reach";
        o["target"] = set_node(p.right);
      } else {
        // PRISM: a target state counts when reached, safe or not; libreach's K' contains K.
        o["type"] = "reach_avoid";
        o["target"] = set_node(p.right);
        o["safe"] = {{"type", "union"}, {"of", {set_node(p.left), set_node(p.right)}}};
      }
      break;
    case Property::Path::Eventually:
    case Property::Path::Next:  // made X by next_step_problem
      o["type"] = "reach";
      o["target"] = set_node(p.right);
      break;
    case Property::Path::Globally:
      o["type"] = "safety";
      o["safe"] = set_node(p.right);
      break;
  }
  return o;
}

std::shared_ptr<const ReachAvoidProblem> next_step_problem(
    const Property& p, std::shared_ptr<const ReachAvoidProblem> problem) {
  if (p.path != Property::Path::Next || !problem) return problem;
  // V_1 = 1_f; V_0 = p_K0 + (1 - p_K0) opt sum_y Q V_1 with K_0 empty: the next operator.
  const CoveringFunction& f = problem->target().at(1);
  std::vector<Real> values(static_cast<std::size_t>(f.size()));
  for (Index x = 0; x < f.size(); ++x)
    values[static_cast<std::size_t>(x)] = f[x];
  std::vector<CoveringFunction> steps;
  steps.push_back(CoveringFunction::dense(std::vector<Real>(values.size(), 0)));
  steps.push_back(CoveringFunction::dense(std::move(values)));
  return std::make_shared<const ReachAvoidProblem>(ReachAvoidProblem::reach(
      problem->kernel_ptr(), CoveringSequence::time_indexed(std::move(steps)), 1,
      problem->direction()));
}

void collect_labels(const StateFormula& f, std::vector<std::string>& out) {
  if (f.kind == StateFormula::Kind::Label) out.push_back(f.label);
  for (const auto& o : f.operands)
    collect_labels(o, out);
}

}  // namespace reach
