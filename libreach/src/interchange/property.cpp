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
    if (word == "Pmax")
      p.direction = Direction::Sup;
    else if (word == "Pmin")
      p.direction = Direction::Inf;
    else
      fail(at, "expected Pmax=? or Pmin=?, got '" + (word.empty() ? rest_word() : word) + "'");
    expect('=', "'=' after " + word);
    expect('?', "'?' (only queries P{max,min}=? are supported, not bounds like P>=0.5)");
    expect('[', "'[' opening the path formula");
    skip();
    const std::size_t path_at = i_;
    std::string op = peek_identifier();
    if (op == "F" || op == "G") {
      identifier();
      p.path = op == "F" ? Property::Path::Eventually : Property::Path::Globally;
      p.bound = bound();
      p.right = formula();
    } else if (op == "X") {
      fail(path_at, "the next operator X is not supported (U, F and G are)");
    } else {
      p.left = formula();
      skip();
      const std::size_t u_at = i_;
      if (identifier() != "U")
        fail(u_at, "expected U (until) after the first state formula, or F or G before it");
      p.path = Property::Path::Until;
      p.bound = bound();
      p.right = formula();
    }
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
    if (c == '!') {
      ++i_;
      return StateFormula{StateFormula::Kind::Not, {}, {unary()}};
    }
    if (c == '(') {
      ++i_;
      StateFormula f = formula();
      expect(')', "')'");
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
    fail(at, "expected a state formula (\"label\", true, false, !, (...)), got '" +
                 (w.empty() ? rest_word() : w) + "'" +
                 (w.empty() ? "" : " (labels are written in double quotes)"));
  }

  std::string_view s_;
  std::string source_;
  std::size_t i_ = 0;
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

std::string to_string(const Property& p) {
  std::string out = p.direction == Direction::Sup ? "Pmax=? [ " : "Pmin=? [ ";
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
  if (p.bound)
    o["horizon"] = *p.bound;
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

void collect_labels(const StateFormula& f, std::vector<std::string>& out) {
  if (f.kind == StateFormula::Kind::Label) out.push_back(f.label);
  for (const auto& o : f.operands)
    collect_labels(o, out);
}

}  // namespace reach
