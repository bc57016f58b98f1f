// SPDX-License-Identifier: Apache-2.0
// The exact encodings of reach-avoid and safety problems as PRISM MDPs (io/prism_export.h).
#include "reach/interchange/prism_export.h"

#include <algorithm>
#include <cctype>
#include <map>

#include "export_files.h"
#include "reach/core/error.h"
#include "reach/interchange/matrix_market.h"
#include "reach/model/row_copies.h"

namespace reach {

std::string_view to_string(PrismEncoding e) {
  for (const auto& [name, value] : kPrismEncodingNames)
    if (value == e) return name;
  return "?";
}

namespace {

// Mass below this is not given a transition of its own: PRISM accepts choices summing to 1
// within 1e-5 and computes with the numbers as given, so the value is the same either way.
constexpr Real kNegligible = 1e-12;

std::string identifier(const std::string& label) {
  std::string out;
  for (char c : label)
    out += std::isalnum(static_cast<unsigned char>(c)) || c == '_' ? c : '_';
  if (out.empty() || std::isdigit(static_cast<unsigned char>(out[0]))) out = "a_" + out;
  return out;
}

bool deterministic(const CoveringSequence& s, Index horizon) {
  for (Index k = 0; k <= (s.is_constant() ? 0 : horizon); ++k) {
    const auto& f = s.at(k);
    for (Index x = 0; x < f.size(); ++x)
      if (f[x] != 0 && f[x] != 1) return false;
  }
  return true;
}

// CSR arrays being assembled, with per-row action names.
struct Assembly {
  std::vector<Index> group{0};
  std::vector<ActionId> action;
  std::vector<Index> row{0};
  std::vector<StateId> column;
  std::vector<Real> value;
  std::vector<std::uint32_t> name;
  std::vector<std::string> names;
  std::map<std::string, std::uint32_t> name_id;

  void entry(Index to, Real p) {
    if (p <= 0) return;
    column.push_back(static_cast<StateId>(to));
    value.push_back(p);
  }
  void end_row(const std::string& action_name) {
    action.push_back(static_cast<ActionId>(static_cast<Index>(action.size()) - group.back()));
    row.push_back(static_cast<Index>(value.size()));
    auto [it, inserted] =
        name_id.try_emplace(action_name, static_cast<std::uint32_t>(names.size()));
    if (inserted) names.push_back(action_name);
    name.push_back(it->second);
  }
  void end_state() { group.push_back(static_cast<Index>(action.size())); }
  void loop(Index self) {
    entry(self, 1);
    end_row("loop");
    end_state();
  }
  LabelledModel finish() {
    LabelledModel m;
    const Index n = static_cast<Index>(group.size()) - 1;
    Index max_action = 0;
    for (ActionId a : action)
      max_action = std::max<Index>(max_action, a);
    m.kernel = std::make_shared<const TransitionKernel>(
        TransitionKernel::from_csr(n, max_action + 1, std::move(group), std::move(action),
                                   std::move(row), std::move(column), std::move(value)));
    m.action_names = std::move(names);
    m.row_action_name = std::move(name);
    return m;
  }
};

// The problem's rows, read through its operator (computed where it does not store them).
struct Rows {
  const KernelOperator& kernel;
  RowGroups groups;
  mutable RowBuffer buffer;
  explicit Rows(const KernelOperator& k) : kernel(k), groups(k.row_groups()) {}
  RowView row(Index r) const { return kernel.row(r, buffer); }
};

PrismEncoding choose_encoding(const ReachAvoidProblem& p, PrismEncoding encoding) {
  const Index N = p.horizon();
  const bool constant = p.target().is_constant() && p.safe().is_constant();
  const bool crisp = deterministic(p.target(), N) && deterministic(p.safe(), N);
  if (encoding == PrismEncoding::Auto)
    encoding = crisp && constant ? PrismEncoding::Labels
               : constant        ? PrismEncoding::Absorbing
                                 : PrismEncoding::TimeExpanded;
  if (p.unbounded() && encoding == PrismEncoding::TimeExpanded)
    throw UnsupportedError(
        "an unbounded problem has time-invariant sets: use the labels or absorbing encoding");
  if (encoding == PrismEncoding::Labels && !(crisp && constant))
    throw UnsupportedError(
        "the labels encoding needs deterministic, time-invariant sets; use absorbing (random "
        "sets) or time_expanded (sets that change with k)");
  if (encoding == PrismEncoding::Absorbing && !constant)
    throw UnsupportedError("the absorbing encoding needs time-invariant sets; use time_expanded");
  return encoding;
}

struct Encoder {
  Encoder(const ReachAvoidProblem& problem, const std::vector<std::string>& action_names,
          const std::vector<std::string>* row_action_names)
      : p(problem),
        names(action_names),
        row_names(row_action_names),
        rows(problem.kernel()),
        opt(problem.direction() == Direction::Sup ? "Pmax=? [ " : "Pmin=? [ ") {}

  const ReachAvoidProblem& p;
  const std::vector<std::string>& names;
  const std::vector<std::string>* row_names;  // per row, an imported file's own names
  Rows rows;
  Assembly a;
  std::vector<std::string> valuation;
  std::string opt;

  std::string bound(Index steps) const {
    return p.unbounded() ? std::string() : "<=" + std::to_string(steps);
  }
  bool safety() const { return p.objective() == Objective::Safety; }
  // A row's name: its own where the model has per-row names ("" stays unnamed), else its
  // action's label.
  std::string name_of(Index r) const {
    if (!row_names) return names[rows.groups.action(r)];
    const std::string& own = (*row_names)[static_cast<std::size_t>(r)];
    return own.empty() ? own : identifier(own);
  }
  // p_K and p_K' at step j (safety: K = S at the last step only).
  Real pK(Index j, Index x) const {
    if (safety()) return j == p.horizon() ? p.safe().at(j)[x] : 0;
    return p.target().at(j)[x];
  }
  Real pKs(Index j, Index x) const { return p.safe().at(j)[x]; }

  void labels(PrismEncoded& out);
  void layers(PrismEncoded& out, bool expanded);
  void layer_state(Index x, Index j, bool expanded, Index goal, Index fail, Index lost,
                   bool& any_lost);
};

void Encoder::labels(PrismEncoded& out) {
  const Index n = p.num_states(), N = p.horizon();
  bool sink = false;
  for (Index r = 0; r < rows.groups.num_rows() && !sink; ++r)
    sink = 1 - row_sum(rows.row(r)) > kNegligible;
  const Index sink_state = n;
  for (Index x = 0; x < n; ++x) {
    for (Index r = rows.groups.begin(x); r < rows.groups.end(x); ++r) {
      const RowView row = rows.row(r);
      for (std::size_t e = 0; e < row.values.size(); ++e)
        a.entry(row.columns[e], row.values[e]);
      if (const Real d = 1 - row_sum(row); d > kNegligible) a.entry(sink_state, d);
      a.end_row(name_of(r));
    }
    a.end_state();
    valuation.push_back("(" + std::to_string(x) + ")");
  }
  if (sink) {
    a.loop(sink_state);
    valuation.push_back("(-1)");
  }
  out.model = a.finish();
  std::vector<StateId> target, safe;
  for (Index x = 0; x < n; ++x) {
    if (!safety() && p.target().at(0)[x] == 1) target.push_back(static_cast<StateId>(x));
    if (p.safe().at(0)[x] == 1) safe.push_back(static_cast<StateId>(x));
  }
  if (safety()) {
    out.model.label_names = {"safe"};
    out.model.label_states = {safe};
    out.property = opt + "G" + bound(N) + " \"safe\" ]";
  } else if (p.objective() == Objective::ReachAvoid && static_cast<Index>(safe.size()) < n) {
    out.model.label_names = {"target", "safe"};
    out.model.label_states = {target, safe};
    out.property = opt + "\"safe\" U" + bound(N) + " \"target\" ]";
  } else {
    out.model.label_names = {"target"};
    out.model.label_states = {target};
    out.property = opt + "F" + bound(N) + " \"target\" ]";
  }
}

// State x of layer j (step j when time-expanded, every step when absorbing).
void Encoder::layer_state(Index x, Index j, bool expanded, Index goal, Index fail, Index lost,
                          bool& any_lost) {
  const Index n = p.num_states(), N = p.horizon();
  const Index step = expanded ? j : 0;
  if (expanded && j == N) {
    // Step N: V_N = p_K[N]; one choice, into goal or fail.
    a.entry(goal, pK(N, x));
    a.entry(fail, 1 - pK(N, x));
    a.end_row("end");
    return;
  }
  for (Index r = rows.groups.begin(x); r < rows.groups.end(x); ++r) {
    const RowView row = rows.row(r);
    if (safety() && !expanded) {
      const Real s = pKs(0, x);
      for (std::size_t e = 0; e < row.values.size(); ++e)
        a.entry(row.columns[e], s * row.values[e]);
      a.entry(fail, 1 - s);
      if (const Real d = s * (1 - row_sum(row)); d > kNegligible) {
        a.entry(lost, d);
        any_lost = true;
      }
    } else {
      const Real in_target = pK(step, x), in_safe = pKs(step, x);
      const Real go_on = std::max<Real>(0, in_safe - in_target);
      const Index next = expanded ? (j + 1) * n : 0;
      for (std::size_t e = 0; e < row.values.size(); ++e)
        a.entry(next + row.columns[e], go_on * row.values[e]);
      a.entry(goal, in_target);
      Real to_fail = 1 - in_safe;
      if (const Real d = go_on * (1 - row_sum(row)); d > kNegligible) to_fail += d;
      a.entry(fail, to_fail);
    }
    a.end_row(name_of(r));
  }
}

void Encoder::layers(PrismEncoded& out, bool expanded) {
  const Index n = p.num_states(), N = p.horizon();
  const Index count = expanded ? N + 1 : 1;
  const Index goal = count * n, fail = goal + 1, lost = goal + 2;
  bool any_lost = false;
  for (Index j = 0; j < count; ++j)
    for (Index x = 0; x < n; ++x) {
      layer_state(x, j, expanded, goal, fail, lost, any_lost);
      a.end_state();
      valuation.push_back(expanded ? "(" + std::to_string(j) + "," + std::to_string(x) + ")"
                                   : "(" + std::to_string(x) + ")");
    }
  a.loop(goal);
  a.loop(fail);
  valuation.push_back(expanded ? "(" + std::to_string(N + 1) + ",-1)" : "(-1)");
  valuation.push_back(expanded ? "(" + std::to_string(N + 1) + ",-2)" : "(-2)");
  if (any_lost) {
    a.entry(fail, 1);
    a.end_row("loop");
    a.end_state();
    valuation.push_back("(-3)");
  }
  out.model = a.finish();
  out.model.label_names = {"goal", "fail"};
  out.model.label_states = {{static_cast<StateId>(goal)}, {static_cast<StateId>(fail)}};
  out.property = safety() && !expanded ? opt + "G" + bound(N + 1) + " !\"fail\" ]"
                                       : opt + "F" + bound(N + 1) + " \"goal\" ]";
  if (expanded) out.model.variables = {"k", "s"};
}

}  // namespace

PrismEncoded encode_for_prism(const ReachAvoidProblem& p,
                              const std::vector<std::string>& action_labels,
                              const std::vector<Index>& initial_states, PrismEncoding encoding,
                              const std::vector<std::string>* row_names) {
  encoding = choose_encoding(p, encoding);
  // Every row is copied out (N + 1 times time-expanded) into the assembler and the model it
  // builds, and the writers format the file in memory (about 30 bytes an entry, up to three
  // times that while the string grows: 8 x the 12 bytes an entry): refused first (issue 30: a
  // factored kernel's export ended in bad_alloc).
  refuse_above_memory_limit(
      (encoding == PrismEncoding::TimeExpanded ? static_cast<double>(p.horizon()) + 1 : 1) *
          (2 + 8) * computed_rows_bytes(p.kernel()),
      "export (" + std::string(to_string(encoding)) + " encoding, " + p.kernel().storage() +
          " kernel multiplied out)");
  const Index m = p.num_actions();
  REACH_THROW_UNLESS(
      static_cast<Index>(action_labels.size()) >= m, ModelError,
      "export: " << action_labels.size() << " action labels for " << m << " actions");
  std::vector<std::string> names;
  for (const auto& l : action_labels)
    names.push_back(identifier(l));
  PrismEncoded out;
  out.encoding = encoding;
  if (row_names && static_cast<Index>(row_names->size()) != p.kernel().row_groups().num_rows())
    row_names = nullptr;  // not this kernel's rows
  Encoder enc(p, names, row_names);
  if (encoding == PrismEncoding::Labels)
    enc.labels(out);
  else
    enc.layers(out, encoding == PrismEncoding::TimeExpanded);
  if (out.model.variables.empty()) out.model.variables = {"s"};
  out.model.valuations = std::move(enc.valuation);
  for (Index s : initial_states)
    out.initial_states.push_back(static_cast<StateId>(s));
  if (out.initial_states.empty()) out.initial_states = {0};
  std::sort(out.initial_states.begin(), out.initial_states.end());
  out.initial_states.erase(std::unique(out.initial_states.begin(), out.initial_states.end()),
                           out.initial_states.end());
  out.model.initial_states = out.initial_states;
  out.model.label_names.insert(out.model.label_names.begin(), "init");
  out.model.label_states.insert(out.model.label_states.begin(), out.initial_states);
  return out;
}

namespace {

using interchange_detail::with_suffix;

void write_property(const std::filesystem::path& props, const std::string& property,
                    interchange_detail::FileSet& files) {
  interchange_detail::AtomicFile& out = files.add(props);
  out.write(property + "\n");
  out.finish();
}

}  // namespace

PrismEncoded export_prism(const ReachAvoidProblem& problem,
                          const std::vector<std::string>& action_labels,
                          const std::vector<Index>& initial_states,
                          const std::filesystem::path& prefix, PrismEncoding encoding,
                          ExplicitFormat format, std::vector<std::filesystem::path>* written,
                          const std::vector<std::string>* row_names) {
  // Every target is checked before any file is written, and all are written before any is
  // named: a failure leaves all the old files (issue 30).
  interchange_detail::FileSet files({with_suffix(prefix, ".tra"), with_suffix(prefix, ".lab"),
                                     with_suffix(prefix, ".sta"), with_suffix(prefix, ".props")});
  PrismEncoded e = encode_for_prism(problem, action_labels, initial_states, encoding, row_names);
  interchange_detail::write_explicit_files(e.model, prefix, format, true, files);
  write_property(with_suffix(prefix, ".props"), e.property, files);
  auto names = files.commit();
  if (written) *written = std::move(names);
  return e;
}

PrismEncoded export_matrix_market(const ReachAvoidProblem& problem,
                                  const std::vector<std::string>& action_labels,
                                  const std::vector<Index>& initial_states,
                                  const std::filesystem::path& prefix, PrismEncoding encoding,
                                  std::vector<std::filesystem::path>* written,
                                  const std::vector<std::string>* row_names) {
  const std::vector<std::filesystem::path> targets = {
      with_suffix(prefix, ".mtx"), with_suffix(prefix, ".groups.mtx"), with_suffix(prefix, ".lab"),
      with_suffix(prefix, ".props")};
  interchange_detail::FileSet files(targets);
  PrismEncoded e = encode_for_prism(problem, action_labels, initial_states, encoding, row_names);
  interchange_detail::write_matrix_market_files(*e.model.kernel, targets[0], targets[1], files);
  interchange_detail::write_labels_file(e.model, targets[2], ExplicitFormat::Prism, files);
  write_property(targets[3], e.property, files);
  auto names = files.commit();
  if (written) *written = std::move(names);
  return e;
}

}  // namespace reach
