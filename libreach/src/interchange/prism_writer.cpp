// SPDX-License-Identifier: Apache-2.0
// Writing PRISM's and Storm's explicit model files (io/prism_explicit.h).
#include <charconv>
#include <limits>
#include <memory>

#include "export_files.h"
#include "reach/core/error.h"
#include "reach/interchange/prism_explicit.h"
#include "reach/interchange/prism_export.h"

namespace reach {

using interchange_detail::with_suffix;

namespace {

// Appends the shortest decimal that reads back as `v`.
void append_real(std::string& out, Real v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void append_index(std::string& out, Index v) {
  char buf[24];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

// Writes a file of a FileSet in blocks, named only when the whole set is (atomic_file.h).
class OutputFile {
 public:
  explicit OutputFile(interchange_detail::AtomicFile& file) : file_(file) {
    buffer_.reserve(1 << 20);
  }
  std::string& buffer() { return buffer_; }
  void flush_if_full() {
    if (buffer_.size() >= (1u << 20)) flush();
  }
  void flush() {
    file_.write(buffer_);
    buffer_.clear();
  }
  // The caller commits once every file of the set is written.
  void close() {
    flush();
    file_.finish();
  }

 private:
  interchange_detail::AtomicFile& file_;
  std::string buffer_;
};

void write_transitions(OutputFile& f, const LabelledModel& m, bool storm) {
  const TransitionKernel& k = *m.kernel;
  const bool dtmc = m.kind == LabelledModelKind::Dtmc;
  std::string& b = f.buffer();
  if (storm) {
    b += dtmc ? "dtmc\n" : "mdp\n";
  } else {
    append_index(b, k.num_states());
    b += ' ';
    if (!dtmc) {
      append_index(b, k.num_rows());
      b += ' ';
    }
    append_index(b, k.num_nonzeros());
    b += '\n';
  }
  const auto cols = k.columns();
  const auto vals = k.values();
  for (Index s = 0; s < k.num_states(); ++s)
    for (Index r = k.group_begin(s); r < k.group_end(s); ++r) {
      const std::string_view name = m.action_name(r);
      for (Index e = k.row_begin(r); e < k.row_end(r); ++e) {
        append_index(b, s);
        b += ' ';
        if (!dtmc) {
          append_index(b, r - k.group_begin(s));
          b += ' ';
        }
        append_index(b, cols[static_cast<std::size_t>(e)]);
        b += ' ';
        append_real(b, vals[static_cast<std::size_t>(e)]);
        if (!name.empty()) {
          b += ' ';
          b += name;
        }
        b += '\n';
      }
      f.flush_if_full();
    }
  f.close();
}

// Always written: it names the initial states.
void write_labels(OutputFile& f, const LabelledModel& m, bool storm) {
  std::string& b = f.buffer();
  std::vector<std::string> names = m.label_names;
  std::vector<const std::vector<StateId>*> sets;
  for (auto& v : m.label_states)
    sets.push_back(&v);
  if (!m.label("init")) {
    names.insert(names.begin(), "init");
    sets.insert(sets.begin(), &m.initial_states);
  }
  if (storm) {
    b += "#DECLARATION\n";
    for (std::size_t i = 0; i < names.size(); ++i)
      b += (i ? " " : "") + names[i];
    b += "\n#END\n";
  } else {
    for (std::size_t i = 0; i < names.size(); ++i)
      b += (i ? " " : "") + std::to_string(i) + "=\"" + names[i] + "\"";
    b += '\n';
  }
  // One line per labelled state, ascending.
  std::vector<std::size_t> pos(sets.size(), 0);
  for (;;) {
    StateId s = std::numeric_limits<StateId>::max();
    bool any = false;
    for (std::size_t i = 0; i < sets.size(); ++i)
      if (pos[i] < sets[i]->size()) {
        s = std::min(s, (*sets[i])[pos[i]]);
        any = true;
      }
    if (!any) break;
    append_index(b, s);
    b += storm ? "" : ":";
    for (std::size_t i = 0; i < sets.size(); ++i)
      if (pos[i] < sets[i]->size() && (*sets[i])[pos[i]] == s) {
        b += ' ';
        if (storm)
          b += names[i];
        else
          append_index(b, static_cast<Index>(i));
        ++pos[i];
      }
    b += '\n';
    f.flush_if_full();
  }
  f.close();
}

void write_states(OutputFile& f, const LabelledModel& m) {
  const TransitionKernel& k = *m.kernel;
  std::string& b = f.buffer();
  if (m.valuations.empty()) {
    b += "(s)\n";
    for (Index s = 0; s < k.num_states(); ++s) {
      append_index(b, s);
      b += ":(";
      append_index(b, s);
      b += ")\n";
      f.flush_if_full();
    }
  } else {
    b += "(";
    for (std::size_t i = 0; i < m.variables.size(); ++i)
      b += (i ? "," : "") + m.variables[i];
    b += ")\n";
    for (Index s = 0; s < k.num_states(); ++s) {
      append_index(b, s);
      b += ':';
      b += m.valuations[static_cast<std::size_t>(s)];
      b += '\n';
      f.flush_if_full();
    }
  }
  f.close();
}

}  // namespace

namespace interchange_detail {

void write_labels_file(const LabelledModel& m, const std::filesystem::path& file,
                       ExplicitFormat format, FileSet& files) {
  OutputFile f(files.add(file));
  write_labels(f, m, format == ExplicitFormat::Storm);
}

void write_explicit_files(const LabelledModel& m, const std::filesystem::path& prefix,
                          ExplicitFormat format, bool write_states_file, FileSet& files) {
  const bool storm = format == ExplicitFormat::Storm;
  const TransitionKernel& k = *m.kernel;
  if (m.kind == LabelledModelKind::Dtmc && k.num_rows() != k.num_states())
    throw ModelError("a DTMC has one choice per state; this model has " +
                     std::to_string(k.num_rows()) + " choices for " +
                     std::to_string(k.num_states()) + " states");
  OutputFile tra(files.add(with_suffix(prefix, ".tra")));
  write_transitions(tra, m, storm);
  OutputFile lab(files.add(with_suffix(prefix, ".lab")));
  write_labels(lab, m, storm);
  if (!m.valuations.empty() || write_states_file) {
    OutputFile sta(files.add(with_suffix(prefix, ".sta")));
    write_states(sta, m);
  }
}

}  // namespace interchange_detail

void write_explicit_labels(const LabelledModel& m, const std::filesystem::path& file,
                           ExplicitFormat format) {
  interchange_detail::FileSet files({file});
  interchange_detail::write_labels_file(m, file, format, files);
  files.commit();
}

std::vector<std::filesystem::path> write_explicit_model(const LabelledModel& m,
                                                        const std::filesystem::path& prefix,
                                                        ExplicitFormat format,
                                                        bool write_states_file) {
  using interchange_detail::with_suffix;
  std::vector<std::filesystem::path> targets = {with_suffix(prefix, ".tra"),
                                                with_suffix(prefix, ".lab")};
  if (!m.valuations.empty() || write_states_file) targets.push_back(with_suffix(prefix, ".sta"));
  interchange_detail::FileSet files(targets);
  interchange_detail::write_explicit_files(m, prefix, format, write_states_file, files);
  return files.commit();
}

}  // namespace reach
