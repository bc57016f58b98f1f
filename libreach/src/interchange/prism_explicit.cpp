// SPDX-License-Identifier: Apache-2.0
// PRISM's and Storm's explicit model files (io/prism_explicit.h): the labelled model, the .lab
// and .sta readers, and the whole import. The .tra reader is prism_transitions.cpp, the writer
// prism_writer.cpp.
#include "reach/interchange/prism_explicit.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <optional>
#include <sstream>

#include "explicit_files.h"
#include "reach/core/error.h"
#include "reach/core/format.h"
#include "text_parsing.h"

namespace reach {

const std::vector<StateId>* LabelledModel::label(std::string_view name) const {
  for (std::size_t i = 0; i < label_names.size(); ++i)
    if (label_names[i] == name) return &label_states[i];
  return nullptr;
}

std::string_view LabelledModel::action_name(Index row) const {
  if (row_action_name.empty()) return {};
  return action_names[row_action_name[static_cast<std::size_t>(row)]];
}

namespace {

using detail::InputFile;
using text::Line;
using text::LineReader;

bool is_blank(const Line& line) {
  for (const char* p = line.begin; p < line.end; ++p)
    if (!text::is_blank_char(*p)) return false;
  return true;
}
bool is_space(char c) {
  return text::is_blank_char(c);
}

// --- .lab ------------------------------------------------------------------------------

struct LabelTable {
  std::vector<std::string> names;
  std::vector<std::vector<StateId>> states;
};

std::string read_small_file(const std::filesystem::path& path) {
  InputFile f(path);
  std::vector<char> buf;
  f.read(0, f.size(), buf);
  return std::string(buf.begin(), buf.end());
}

// A .lab file read in two parts: the declaration of the labels (PRISM's 0="init" ... on one
// line, or Storm's #DECLARATION ... #END), then one line per labelled state.
class LabelReader {
 public:
  LabelReader(const std::string& text, std::string file, Index n)
      : file_(std::move(file)), n_(n), reader_(text.data(), text.data() + text.size(), 1, file_) {}

  LabelTable read(ExplicitFormat format) {
    bool got_first = false;
    while (!got_first && reader_.next(line_))
      got_first = !is_blank(line_);
    if (!got_first)
      throw FileFormatError(file_, 1, 0,
                            "the label file is empty: expected the declaration of the labels, "
                            "e.g. 0=\"init\" 1=\"safe\"");
    storm_ = std::string_view(line_.begin, static_cast<std::size_t>(line_.end - line_.begin))
                 .starts_with("#DECLARATION");
    if (format == ExplicitFormat::Prism && storm_)
      throw FileFormatError(file_, line_.number, 1,
                            "a Storm label file (#DECLARATION), but the model is in PRISM's "
                            "format");
    declaration_line_ = line_.number;
    if (storm_)
      read_storm_declaration();
    else
      read_prism_declaration();
    if (!by_name_.count("init"))
      throw FileFormatError(file_, declaration_line_, 0,
                            "no \"init\" label is declared: a label file must name the initial "
                            "states (PRISM: \"Imported model has no initial states\")");
    while (reader_.next(line_))
      read_state_line();
    for (auto& v : t_.states)
      std::sort(v.begin(), v.end());
    if (t_.states[by_name_.at("init")].empty())
      throw FileFormatError(file_, declaration_line_, 0,
                            "no state carries the \"init\" label: the model has no initial state");
    return std::move(t_);
  }

 private:
  void declare(std::string name, Index index, const Line& where, Index col) {
    if (name.empty()) throw FileFormatError(file_, where.number, col, "expected a label name");
    if (auto why = text::name_problem(name, "label name"); !why.empty())
      throw FileFormatError(file_, where.number, col, why);
    if (!by_name_.emplace(name, t_.names.size()).second)
      throw FileFormatError(file_, where.number, col, "label \"" + name + "\" is declared twice");
    if (index >= 0 && !by_index_.emplace(index, t_.names.size()).second)
      throw FileFormatError(file_, where.number, col,
                            "label index " + std::to_string(index) + " is declared twice");
    t_.names.push_back(std::move(name));
    t_.states.emplace_back();
  }

  void read_storm_declaration() {
    bool ended = false;
    while (reader_.next(line_)) {
      text::Tokens tok(line_, file_);
      if (tok.at_end()) continue;
      if (tok.peek_word() == "#END") {
        ended = true;
        break;
      }
      if (std::isdigit(static_cast<unsigned char>(tok.peek_word()[0])))
        throw FileFormatError(file_, declaration_line_, 0,
                              "#DECLARATION without a closing #END (line " +
                                  std::to_string(line_.number) + " lists a state's labels)");
      while (!tok.at_end()) {
        const Index col = tok.column();
        declare(std::string(tok.take_word()), -1, line_, col);
      }
    }
    if (!ended)
      throw FileFormatError(file_, declaration_line_, 0, "#DECLARATION without a closing #END");
  }

  // 0="init" 1="deadlock" ...
  void read_prism_declaration() {
    text::Tokens tok(line_, file_);
    while (!tok.at_end()) {
      const Index col = tok.column();
      const std::string_view item = tok.take_word();
      const auto eq = item.find('=');
      Index index = -1;
      if (eq == std::string_view::npos ||
          std::from_chars(item.data(), item.data() + eq, index).ec != std::errc() || index < 0 ||
          item.size() < eq + 3 || item[eq + 1] != '"' || item.back() != '"')
        throw FileFormatError(
            file_, line_.number, col,
            "expected a label declaration INDEX=\"NAME\", got '" + std::string(item) + "'");
      declare(std::string(item.substr(eq + 2, item.size() - eq - 3)), index, line_, col);
    }
  }

  // "s: i j ..." (PRISM) or "s name name ..." (Storm).
  void read_state_line() {
    text::Tokens tok(line_, file_);
    if (tok.at_end()) return;
    const Index col = tok.column();
    const Index s = storm_ ? tok.take_index("a state index")
                           : tok.take_index_colon("a state index followed by ':'");
    if (s >= n_)
      throw FileFormatError(file_, line_.number, col,
                            "state " + std::to_string(s) + " does not exist (the model has " +
                                std::to_string(n_) + " states)");
    if (storm_ && s <= previous_state_)
      throw FileFormatError(file_, line_.number, col,
                            "state " + std::to_string(s) + " after state " +
                                std::to_string(previous_state_) +
                                ": Storm's label files list states in strictly ascending order");
    if (auto [it, inserted] = state_line_.emplace(s, line_.number); !inserted)
      throw FileFormatError(file_, line_.number, col,
                            "state " + std::to_string(s) + " is listed twice (also at line " +
                                std::to_string(it->second) + ")");
    previous_state_ = s;
    while (!tok.at_end()) {
      const Index lc = tok.column();
      auto& v = t_.states[storm_ ? storm_label(tok, lc) : prism_label(tok, lc)];
      if (!v.empty() && v.back() == static_cast<StateId>(s))
        throw FileFormatError(file_, line_.number, lc, "the same label twice on one state");
      v.push_back(static_cast<StateId>(s));
    }
  }

  std::size_t storm_label(text::Tokens& tok, Index lc) {
    const std::string_view name = tok.take_word();
    auto it = by_name_.find(name);
    if (it == by_name_.end())
      throw FileFormatError(
          file_, line_.number, lc,
          "label \"" + std::string(name) + "\" was never declared (between #DECLARATION and #END)");
    return it->second;
  }

  std::size_t prism_label(text::Tokens& tok, Index lc) {
    const Index i = tok.take_index("a label index");
    auto it = by_index_.find(i);
    if (it == by_index_.end())
      throw FileFormatError(file_, line_.number, lc,
                            "label index " + std::to_string(i) + " was never declared (line " +
                                std::to_string(declaration_line_) + ")");
    return it->second;
  }

  std::string file_;
  Index n_;
  LineReader reader_;
  Line line_;
  LabelTable t_;
  bool storm_ = false;
  Index declaration_line_ = 0, previous_state_ = -1;
  std::map<std::string, std::size_t, std::less<>> by_name_;
  std::map<Index, std::size_t> by_index_;
  std::map<Index, Index> state_line_;
};

LabelTable read_labels(const std::filesystem::path& path, Index n, ExplicitFormat format) {
  const std::string text = read_small_file(path);
  return LabelReader(text, path.string(), n).read(format);
}

// --- .sta ------------------------------------------------------------------------------

void read_states(const std::filesystem::path& path, Index n, LabelledModel& m) {
  const std::string text = read_small_file(path);
  const std::string file = path.string();
  LineReader reader(text.data(), text.data() + text.size(), 1, file);
  Line line;
  if (!reader.next(line) || is_blank(line))
    throw FileFormatError(file, 1, 0, "expected the variable names, e.g. (x,y)");
  std::string_view head(line.begin, static_cast<std::size_t>(line.end - line.begin));
  while (!head.empty() && is_space(head.back()))
    head.remove_suffix(1);
  if (head.size() < 2 || head.front() != '(' || head.back() != ')')
    throw FileFormatError(file, line.number, 1,
                          "expected the variable names in parentheses, e.g. (x,y)");
  if (auto at = text::invalid_utf8_at(head); at != std::string_view::npos)
    throw FileFormatError(file, line.number, static_cast<Index>(at) + 1,
                          "the variable names are not valid UTF-8");
  std::string_view vars = head.substr(1, head.size() - 2);
  while (!vars.empty()) {
    auto comma = vars.find(',');
    m.variables.emplace_back(vars.substr(0, comma));
    if (comma == std::string_view::npos) break;
    vars.remove_prefix(comma + 1);
  }
  m.valuations.reserve(static_cast<std::size_t>(n));
  while (reader.next(line)) {
    text::Tokens tok(line, file);
    if (tok.at_end()) continue;
    const Index col = tok.column();
    const Index s = tok.take_index_colon("a state index followed by ':'");
    if (s != static_cast<Index>(m.valuations.size()))
      throw FileFormatError(file, line.number, col,
                            "expected state " + std::to_string(m.valuations.size()) + ", got " +
                                std::to_string(s) + " (states are listed once each, in order)");
    if (s >= n)
      throw FileFormatError(file, line.number, col,
                            "state " + std::to_string(s) + " does not exist (the model has " +
                                std::to_string(n) + " states)");
    std::string rest(tok.rest());
    while (!rest.empty() && is_space(rest.back()))
      rest.pop_back();
    const auto values = std::count(rest.begin(), rest.end(), ',') + 1;
    if (rest.size() < 2 || rest.front() != '(' || rest.back() != ')' ||
        static_cast<std::size_t>(values) != m.variables.size())
      throw FileFormatError(file, line.number, tok.column(),
                            "expected " + std::to_string(m.variables.size()) +
                                " values in parentheses, got '" + rest + "'");
    if (auto at = text::invalid_utf8_at(rest); at != std::string_view::npos)
      throw FileFormatError(file, line.number, tok.column() + static_cast<Index>(at),
                            "the values are not valid UTF-8");
    m.valuations.push_back(std::move(rest));
  }
  if (static_cast<Index>(m.valuations.size()) != n)
    throw FileFormatError(file, line.number, 0,
                          "the file lists " + std::to_string(m.valuations.size()) +
                              " states, the model has " + std::to_string(n));
}
}  // namespace

void read_explicit_labels(const std::filesystem::path& labels, LabelledModel& model,
                          ExplicitFormat format) {
  LabelTable t = read_labels(labels, model.num_states(), format);
  model.label_names = std::move(t.names);
  model.label_states = std::move(t.states);
  model.initial_states = *model.label("init");
}

LabelledModel read_explicit_model(const ExplicitModelFiles& files,
                                  const ExplicitImportOptions& options,
                                  ExplicitImportReport* report_out) {
  const auto t0 = std::chrono::steady_clock::now();
  ExplicitImportReport report;
  LabelledModel model;
  detail::read_transitions_file(InputFile(files.transitions), files.format, options, model, report);
  const Index n = model.num_states();
  if (!files.labels.empty()) {
    read_explicit_labels(files.labels, model, files.format);
  } else {
    model.initial_states = {0};
  }
  if (!files.states.empty()) read_states(files.states, n, model);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (report_out) *report_out = report;
  return model;
}

}  // namespace reach
