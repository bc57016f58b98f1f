// SPDX-License-Identifier: Apache-2.0
// Reading PRISM's and Storm's .tra files (io/prism_explicit.h), built for 10^6-10^8 states.
//
// Two parallel passes over chunks cut at choice boundaries:
//   pass 1 counts each chunk's lines and choices, so every chunk knows where its entries go;
//   pass 2 parses each chunk straight into the final CSR arrays and checks it.
// A chunk is read into a per-thread buffer with pread, so memory is the kernel plus one chunk
// per thread, whatever the file's size. Errors are collected per chunk and the first in file
// order is thrown, so a message does not depend on the number of threads.
#include <algorithm>
#include <atomic>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <exception>
#include <map>
#include <memory>
#include <new>
#include <optional>
#include <span>
#include <sstream>
#include <thread>

#include <sys/mman.h>

#include "explicit_files.h"
#include "prism_chunks.h"
#include "reach/core/error.h"
#include "reach/core/format.h"
#include "text_parsing.h"

namespace reach::detail {

namespace {

using text::Line;
using text::LineReader;

// (state, choice) of a transition line; choice is 0 for DTMCs.
template <class Body>
void parallel_chunks(std::size_t n, int threads, Body&& body) {
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    std::vector<char> buffer;
    for (std::size_t i; (i = next.fetch_add(1)) < n;)
      body(i, buffer);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t)
    pool.emplace_back(worker);
  worker();
  for (auto& t : pool)
    t.join();
}

void count_chunk(const InputFile& file, const TraLayout& layout, Chunk& c, std::vector<char>& buf) {
  file.read(c.begin, c.end - c.begin, buf);
  LineReader reader(buf.data(), buf.data() + buf.size(), 0, file.path());
  Line line;
  std::optional<Key> previous;
  while (reader.next(line)) {
    ++c.lines;
    if (is_blank(line)) continue;
    ++c.entries;
    auto key = peek_key(line, layout.kind);
    if (!key || !previous || !(*key == *previous)) {
      ++c.rows;
      if (c.rows == 1) c.first_key = key.value_or(Key{});
    }
    previous = key.value_or(Key{-2, -2});
    c.last_key = *previous;
  }
}

// The CSR arrays, allocated without being zeroed: pass 2 writes every element, and the pages
// are first touched by the threads that fill them (zeroing 10^8 entries serially took longer
// than parsing them). The kernel reads them in place (TransitionKernel::from_csr_view).
template <class T>
struct Buffer {
  struct Unmap {
    std::size_t bytes;
    void operator()(T* p) const { ::munmap(p, bytes); }
  };
  std::unique_ptr<T[], Unmap> data{nullptr, Unmap{0}};
  std::size_t size = 0;
  // Anonymous pages, asked to be huge: a 10^8-entry kernel is 3 * 10^5 faults of 4 KiB pages
  // (a third of the import time on a virtual machine) but 600 of 2 MiB ones.
  void allocate(std::size_t n) {
    const std::size_t bytes = std::max<std::size_t>(n, 1) * sizeof(T);
    void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
    ::madvise(p, bytes, MADV_HUGEPAGE);  // advice only: without it, ordinary pages
#endif
    data = std::unique_ptr<T[], Unmap>(static_cast<T*>(p), Unmap{bytes});
    size = n;
  }
  T& operator[](std::size_t i) {
    return data[i];
  }
  T& back() {
    return data[size - 1];
  }
  std::span<const T> span() const {
    return {data.get(), size};
  }
};

struct KernelArrays {
  Index num_states = 0;
  // Entries of row_group_start but the last: min(num_states, rows), so that a header claiming
  // 10^9 states allocates no more than the file's choices (issue 30); a file with fewer choices
  // than states is refused ("state N has no transitions") before the array is used whole.
  Index group_capacity = 0;
  Buffer<Index> row_group_start;
  Buffer<ActionId> row_action;
  Buffer<Index> row_start;
  Buffer<StateId> column;
  Buffer<Real> value;
};

struct Entry {
  StateId column;
  Real value;
  Index line;
  Index col;
};

// One chunk of a .tra parsed into its share of the kernel's arrays (rows, entries, names): the
// lines checked, each row sorted, its sum checked (and normalised if asked).
class ChunkParser {
 public:
  ChunkParser(const InputFile& input, const TraLayout& layout, const ExplicitImportOptions& options,
              Key previous_key, Chunk& chunk, KernelArrays& arrays)
      : file(input),
        opt(options),
        c(chunk),
        k(arrays),
        mdp(layout.kind == LabelledModelKind::Mdp),
        storm(layout.format == ExplicitFormat::Storm),
        n(arrays.num_states),
        e(chunk.entry_offset),
        r(chunk.row_offset - 1),
        key_now(previous_key) {
    row.reserve(64);
  }

  void parse(std::vector<char>& buf) {
    file.read(c.begin, c.end - c.begin, buf);
    LineReader reader(buf.data(), buf.data() + buf.size(), c.first_line, file.path());
    Line line;
    while (reader.next(line))
      if (!is_blank(line)) parse_line(line);
    finish_row();
    c.last_key = key_now;
  }

 private:
  void parse_line(const Line& line) {
    text::Tokens tok(line, file.path());
    Key key;
    const Index state_col = tok.column();
    key.state = tok.take_index("a source state");
    key.choice = 0;
    Index choice_col = state_col;
    if (mdp) {
      choice_col = tok.column();
      key.choice = tok.take_index("a choice index");
    }
    if (key.state >= n)
      throw FileFormatError(file.path(), line.number, state_col,
                            "state " + std::to_string(key.state) + " does not exist (" +
                                (storm ? "" : "the header declares ") + std::to_string(n) +
                                " states)");
    const Index target_col = tok.column();
    const Index target = tok.take_index("a target state");
    if (target >= n)
      throw FileFormatError(
          file.path(), line.number, target_col,
          "target state " + std::to_string(target) + " does not exist (" + std::to_string(n) +
              " states" +
              (storm ? ", the highest with transitions of its own is " + std::to_string(n - 1)
                     : " declared in the header") +
              ")");
    const Index p_col = tok.column();
    const Real p = tok.take_real("a probability");
    if (!(p > 0 && p <= 1))
      throw FileFormatError(file.path(), line.number, p_col,
                            "expected a probability in (0, 1], got " + tok.last_token());
    std::optional<std::string_view> name;
    Index name_col = 0;
    if (!tok.at_end()) {
      name_col = tok.column();
      name = tok.take_word();
      if (!storm) tok.expect_end("after the action name");
    }
    if (!(key == key_now)) {
      // A new choice: it must follow the previous one (same state, next choice; or the next
      // state, choice 0).
      finish_row();
      const bool next_choice =
          mdp && key.state == key_now.state && key.choice == key_now.choice + 1;
      const bool next_state = key.state == key_now.state + 1 && key.choice == 0;
      if (!next_choice && !next_state) out_of_order(line, key, state_col, choice_col);
      start_row(line, key, name, name_col);
    } else if (!storm && name != row_name) {
      action_mismatch(line, key, name, name_col);
    }
    if (row.size() >= 1u << 24)
      throw FileFormatError(file.path(), line.number, 0, "a choice with more than 2^24 successors");
    row.push_back({static_cast<StateId>(target), p, line.number, target_col});
  }

  void start_row(const Line& line, const Key& key, std::optional<std::string_view> name,
                 Index name_col) {
    ++r;
    // Never true when earlier lines are in order (each state before has a choice); a chunk
    // after a bad one may get here, and that earlier error is the one reported.
    if (key.state >= k.group_capacity)
      throw FileFormatError(file.path(), line.number, 0, "more states than the file's choices");
    if (key.choice == 0) k.row_group_start[static_cast<std::size_t>(key.state)] = r;
    k.row_start[static_cast<std::size_t>(r)] = e;
    k.row_action[static_cast<std::size_t>(r)] = static_cast<ActionId>(key.choice);
    c.max_choice = std::max(c.max_choice, key.choice);
    key_now = key;
    row_line = line.number;
    row_name = name;
    row_name_col = name_col;
    std::uint32_t id = static_cast<std::uint32_t>(-1);
    if (!storm && !name && unnamed_id != id) {
      id = unnamed_id;  // the common case of files that name nothing: no lookup per row
    } else if (!storm) {
      // An unnamed choice (PRISM writes none on the self-loops it adds to deadlocks) is kept as
      // the name "", which no token can be: action_name() is "" and the writer writes none.
      const std::string_view word = name.value_or(std::string_view{});
      auto [it, inserted] =
          name_ids.try_emplace(std::string(word), static_cast<std::uint32_t>(c.names.size()));
      if (inserted) {
        // Checked once per distinct name: action names end up in summary.json.
        if (auto why = text::name_problem(word, "action name"); !why.empty())
          throw FileFormatError(file.path(), line.number, name_col, why);
        c.names.emplace_back(word);
      }
      id = it->second;
      if (!name) unnamed_id = id;
      c.any_name |= name.has_value();
    }
    c.row_name.push_back(id);
  }

  // The current row is complete: sorted, checked, stored.
  void finish_row() {
    if (row.empty()) return;
    // Rows are short (a handful of successors): insertion sort, std::sort for long ones.
    if (row.size() <= 32) {
      for (std::size_t i = 1; i < row.size(); ++i)
        for (std::size_t j = i; j > 0 && row[j].column < row[j - 1].column; --j)
          std::swap(row[j], row[j - 1]);
    } else {
      std::sort(row.begin(), row.end(),
                [](const Entry& a, const Entry& b) { return a.column < b.column; });
    }
    Real sum = 0;
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i > 0 && row[i].column == row[i - 1].column) {
        const auto& [first, second] = std::minmax(row[i - 1].line, row[i].line);
        throw FileFormatError(file.path(), second, 0,
                              "duplicate transition: state " + std::to_string(key_now.state) +
                                  (mdp ? ", choice " + std::to_string(key_now.choice) : "") +
                                  " to state " + std::to_string(row[i].column) +
                                  " is given twice (also at line " + std::to_string(first) + ")");
      }
      sum += row[i].value;
    }
    // PRISM's check: |sum - 1| against an absolute tolerance (its -sumroundoff, 1e-5). With
    // normalize, each choice is divided by its sum first, so the check cannot refuse it.
    const Real deviation = std::abs(sum - 1);
    if (!opt.normalize && !(deviation <= opt.sum_tolerance)) {
      std::ostringstream msg;
      msg << "the probabilities of state " << key_now.state;
      if (mdp) msg << ", choice " << key_now.choice;
      msg << " (lines " << row_line << "-" << row_line + static_cast<Index>(row.size()) - 1
          << ") sum to " << round_trip(sum) << ", expected 1 (within "
          << round_trip(opt.sum_tolerance) << "; set sum_tolerance, or normalize to divide "
          << "each choice by its sum)";
      throw FileFormatError(file.path(), row_line, 0, msg.str());
    }
    // PRISM keeps a choice summing above 1 within the tolerance as it is; here a row may not
    // exceed 1 (the solvers' values stay probabilities), so it is divided by its sum, and counted.
    const bool above_one = !(sum <= 1 + kRowSumTolerance);
    if (above_one && !opt.normalize) ++c.scaled_down;
    c.largest_deviation = std::max(c.largest_deviation, deviation);
    const Real scale = opt.normalize || above_one ? 1 / sum : 1;
    for (const auto& x : row) {
      k.column[static_cast<std::size_t>(e)] = x.column;
      k.value[static_cast<std::size_t>(e)] = x.value * scale;
      ++e;
    }
    row.clear();
  }

  [[noreturn]] void out_of_order(const Line& line, const Key& key, Index state_col,
                                 Index choice_col) const {
    std::string expected =
        key_now.state < 0 ? std::string("the first line to be state 0") + (mdp ? ", choice 0" : "")
                          : (mdp ? "state " + std::to_string(key_now.state) + ", choice " +
                                       std::to_string(key_now.choice) + " or " +
                                       std::to_string(key_now.choice + 1) + ", or state " +
                                       std::to_string(key_now.state + 1) + ", choice 0"
                                 : "state " + std::to_string(key_now.state) + " or " +
                                       std::to_string(key_now.state + 1));
    std::string why;
    if (key.state > key_now.state + 1 || (key_now.state < 0 && key.state > 0))
      why = "; state " + std::to_string(key_now.state + 1) +
            " has no transitions (every state needs a choice: give absorbing states a "
            "self-loop)";
    else if (key.state < key_now.state ||
             (key.state == key_now.state && key.choice <= key_now.choice))
      why = "; lines must be sorted by state, then choice, and each choice given once";
    else if (mdp && key.state == key_now.state + 1 && key.choice != 0)
      why = "; choices of a state count from 0";
    else if (mdp)
      why = "; choice " + std::to_string(key_now.choice + 1) + " is missing";
    throw FileFormatError(file.path(), line.number,
                          mdp && key.state == key_now.state ? choice_col : state_col,
                          "expected " + expected + ", got state " + std::to_string(key.state) +
                              (mdp ? ", choice " + std::to_string(key.choice) : "") + why);
  }

  [[noreturn]] void action_mismatch(const Line& line, const Key& key,
                                    std::optional<std::string_view> name, Index name_col) const {
    throw FileFormatError(file.path(), line.number, name ? name_col : 0,
                          "the action of state " + std::to_string(key.state) + ", choice " +
                              std::to_string(key.choice) + " is " +
                              (name ? "'" + std::string(*name) + "'" : "not named") + " here but " +
                              (row_name ? "'" + std::string(*row_name) + "'" : "not named") +
                              " at line " + std::to_string(row_line) +
                              (row_name ? ", column " + std::to_string(row_name_col) : "") +
                              " (a choice has one action)");
  }

  const InputFile& file;
  const ExplicitImportOptions& opt;
  Chunk& c;
  KernelArrays& k;
  const bool mdp, storm;
  const Index n;
  Index e;                 // next entry
  Index r;                 // current row
  Key key_now;             // key of the current row
  Index row_line = 0;      // first line of the current row
  std::vector<Entry> row;  // entries of the current row (sorted at its end)
  std::map<std::string, std::uint32_t, std::less<>> name_ids;
  std::uint32_t unnamed_id = static_cast<std::uint32_t>(-1);  // id of "" once met
  std::optional<std::string_view> row_name;  // name of the current row's first line
  Index row_name_col = 0;
};

void parse_chunk(const InputFile& file, const TraLayout& layout, const ExplicitImportOptions& opt,
                 Key previous_key, Chunk& c, KernelArrays& k, std::vector<char>& buf) {
  ChunkParser(file, layout, opt, previous_key, c, k).parse(buf);
}

void throw_first(std::vector<Chunk>& chunks) {
  for (auto& c : chunks)
    if (c.error) std::rethrow_exception(c.error);
}

int thread_count(int requested) {
  if (requested > 0) return requested;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// The body against itself and the header.
void check_counts(const InputFile& file, const TraLayout& layout, const Key& last_key,
                  Index num_states, Index lines, Index entries, Index rows) {
  if (last_key.state + 1 < num_states)
    throw FileFormatError(file.path(), lines - 1, 0,
                          "state " + std::to_string(last_key.state + 1) +
                              " has no transitions (the header declares " +
                              std::to_string(num_states) +
                              " states; every state needs a choice: give absorbing states a "
                              "self-loop)");
  if (layout.format != ExplicitFormat::Storm) {
    if (layout.header_entries != entries)
      throw FileFormatError(file.path(), 1, layout.col_entries,
                            "the header declares " + std::to_string(layout.header_entries) +
                                " transitions, the file has " + std::to_string(entries));
    if (layout.kind == LabelledModelKind::Mdp && layout.header_choices != rows)
      throw FileFormatError(file.path(), 1, layout.col_choices,
                            "the header declares " + std::to_string(layout.header_choices) +
                                " choices, the file has " + std::to_string(rows));
  }
}

// Action names: merge the chunks' tables (PRISM's dialect; Storm ignores the text). Files that
// name some choices and not others are PRISM's own output (issue 30): the unnamed ones are "".
void merge_action_names(const std::vector<Chunk>& chunks, Index rows, LabelledModel& model) {
  bool any_name = false;
  for (const auto& c : chunks)
    any_name |= c.any_name;
  if (any_name) {
    std::map<std::string, std::uint32_t, std::less<>> global;
    model.row_action_name.resize(static_cast<std::size_t>(rows));
    for (const auto& c : chunks) {
      std::vector<std::uint32_t> remap(c.names.size());
      for (std::size_t j = 0; j < c.names.size(); ++j) {
        auto [it, inserted] =
            global.try_emplace(c.names[j], static_cast<std::uint32_t>(model.action_names.size()));
        if (inserted) model.action_names.push_back(c.names[j]);
        remap[j] = it->second;
      }
      for (std::size_t j = 0; j < c.row_name.size(); ++j)
        model.row_action_name[static_cast<std::size_t>(c.row_offset) + j] = remap[c.row_name[j]];
    }
  }
}

KernelArrays read_transitions(const InputFile& file, const TraLayout& layout,
                              const ExplicitImportOptions& opt, LabelledModel& model,
                              ExplicitImportReport& report) {
  const int threads = thread_count(opt.threads);
  report.threads = threads;
  auto chunks = cut_chunks(file, layout, std::max<Index>(opt.chunk_bytes, 1024));
  parallel_chunks(chunks.size(), threads, [&](std::size_t i, std::vector<char>& buf) {
    try {
      count_chunk(file, layout, chunks[i], buf);
    } catch (...) {
      chunks[i].error = std::current_exception();
    }
  });
  throw_first(chunks);
  Index lines = layout.body_line, entries = 0, rows = 0;
  Key last_key;
  for (auto& c : chunks) {
    c.first_line = lines;
    c.entry_offset = entries;
    c.row_offset = rows;
    lines += c.lines;
    entries += c.entries;
    rows += c.rows;
    if (c.rows > 0) last_key = c.last_key;
  }
  const bool storm = layout.format == ExplicitFormat::Storm;
  if (entries == 0)
    throw FileFormatError(file.path(), layout.body_line, 0,
                          "expected transitions after the header, found none");
  KernelArrays k;
  // Storm gives no counts: the states are those with choices (checked to be 0..n-1).
  k.num_states = storm ? last_key.state + 1 : layout.header_states;
  if (k.num_states < 1 || k.num_states > kMaxStates)
    throw FileFormatError(file.path(), lines - 1, 0,
                          "the last line's source state is not a valid state index");
  k.group_capacity = std::min(k.num_states, rows);
  k.row_group_start.allocate(static_cast<std::size_t>(k.group_capacity) + 1);
  k.row_action.allocate(static_cast<std::size_t>(rows));
  k.row_start.allocate(static_cast<std::size_t>(rows) + 1);
  k.column.allocate(static_cast<std::size_t>(entries));
  k.value.allocate(static_cast<std::size_t>(entries));

  std::vector<Key> previous(chunks.size());
  for (std::size_t i = 1; i < chunks.size(); ++i)
    previous[i] = chunks[i - 1].rows > 0 ? chunks[i - 1].last_key : previous[i - 1];
  parallel_chunks(chunks.size(), threads, [&](std::size_t i, std::vector<char>& buf) {
    try {
      parse_chunk(file, layout, opt, previous[i], chunks[i], k, buf);
    } catch (...) {
      chunks[i].error = std::current_exception();
    }
  });
  throw_first(chunks);

  check_counts(file, layout, last_key, k.num_states, lines, entries, rows);
  k.row_group_start.back() = rows;
  k.row_start.back() = entries;

  merge_action_names(chunks, rows, model);
  for (const auto& c : chunks) {
    report.largest_sum_deviation = std::max(report.largest_sum_deviation, c.largest_deviation);
    report.choices_scaled_down += c.scaled_down;
  }
  return k;
}

}  // namespace

void read_transitions_file(const InputFile& tra, ExplicitFormat format,
                           const ExplicitImportOptions& options, LabelledModel& model,
                           ExplicitImportReport& report) {
  report.bytes = tra.size();
  const TraLayout layout = read_header(tra, format);
  report.format = layout.format;
  model.kind = layout.kind;
  auto k = std::make_shared<KernelArrays>(read_transitions(tra, layout, options, model, report));
  Index max_choice = 0;
  for (ActionId a : k->row_action.span())
    max_choice = std::max<Index>(max_choice, a);
  model.kernel = std::make_shared<const TransitionKernel>(TransitionKernel::from_csr_view(
      k->num_states, max_choice + 1, k->row_group_start.span(), k->row_action.span(),
      k->row_start.span(), k->column.span(), k->value.span(), k));
}

}  // namespace reach::detail
