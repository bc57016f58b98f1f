// SPDX-License-Identifier: Apache-2.0
// Matrix Market kernels (io/matrix_market.h). Serial: Matrix Market is the format of tools
// that write matrices, not the bulk path (PRISM's explicit files are; io/prism_explicit.h).
#include "reach/interchange/matrix_market.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>

#include "explicit_files.h"
#include "export_files.h"
#include "reach/core/error.h"
#include "reach/core/format.h"
#include "text_parsing.h"

namespace reach {

namespace {

using text::Line;
using text::LineReader;
using text::Tokens;

// A regular file's text, at most its size at open: a FIFO or a device (/dev/zero) is refused
// rather than read until memory runs out (issue 30).
std::string read_text(const std::filesystem::path& path) {
  const detail::InputFile file(path);
  std::vector<char> bytes;
  file.read(0, file.size(), bytes);
  return std::string(bytes.begin(), bytes.end());
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (auto& c : out)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Checks the banner and returns the reader positioned after the comments, at the size line.
void read_banner(LineReader& reader, Line& line, const std::string& file, const char* format,
                 const char* field) {
  if (!reader.next(line))
    throw FileFormatError(file, 1, 0, "the file is empty: expected a %%MatrixMarket banner");
  Tokens tok(line, file);
  const std::string banner = lower(tok.take_word());
  if (banner != "%%matrixmarket")
    throw FileFormatError(file, 1, 1, "expected the banner %%MatrixMarket, got '" + banner + "'");
  const char* expected[] = {"matrix", format, field, "general"};
  for (const char* want : expected) {
    const Index col = tok.column();
    const std::string got = lower(tok.take_word());
    if (got != want)
      throw FileFormatError(file, 1, col,
                            std::string("expected '") + want + "', got '" + got +
                                "' (the banner must read %%MatrixMarket matrix " + format + " " +
                                field + " general)");
  }
  while (reader.next(line)) {
    Tokens t(line, file);
    if (t.at_end() || line.begin[0] == '%') continue;
    return;
  }
  throw FileFormatError(file, line.number, 0, "expected the size line after the banner");
}

std::vector<Index> read_row_groups(const std::filesystem::path& path) {
  const std::string text = read_text(path);
  const std::string file = path.string();
  LineReader reader(text.data(), text.data() + text.size(), 1, file);
  Line line;
  read_banner(reader, line, file, "array", "integer");
  Tokens size(line, file);
  const Index rows = size.take_index("the number of rows (states + 1)");
  const Index col = size.column();
  const Index cols = size.take_index("the number of columns (1)");
  if (cols != 1) throw FileFormatError(file, line.number, col, "expected 1 column");
  if (rows < 2) throw FileFormatError(file, line.number, 1, "expected at least 2 rows (1 state)");
  std::vector<Index> starts;
  while (reader.next(line)) {
    Tokens t(line, file);
    if (t.at_end() || line.begin[0] == '%') continue;
    const Index c = t.column();
    const Index v = t.take_index("a row-group start");
    t.expect_end("after the value");
    if (starts.empty() ? v != 0 : v <= starts.back())
      throw FileFormatError(
          file, line.number, c,
          starts.empty() ? "the first row-group start must be 0"
                         : "row-group starts must increase (every state needs a choice): " +
                               std::to_string(v) + " after " + std::to_string(starts.back()));
    if (static_cast<Index>(starts.size()) == rows)
      throw FileFormatError(file, line.number, c,
                            "more values than the " + std::to_string(rows) + " declared");
    starts.push_back(v);
  }
  if (static_cast<Index>(starts.size()) != rows)
    throw FileFormatError(file, line.number, 0,
                          "the size line declares " + std::to_string(rows) +
                              " values, the file has " + std::to_string(starts.size()));
  return starts;
}

struct Triplet {
  Index row;
  StateId column;
  Real value;
  Index line;
};

}  // namespace

// The entries after the size line, checked against it.
std::vector<Triplet> read_triplets(LineReader& reader, Line& line, const std::string& file,
                                   Index rows, Index cols, Index nnz) {
  std::vector<Triplet> entries;
  entries.reserve(static_cast<std::size_t>(std::min<Index>(nnz, Index{1} << 26)));
  while (reader.next(line)) {
    Tokens t(line, file);
    if (t.at_end() || line.begin[0] == '%') continue;
    if (static_cast<Index>(entries.size()) == nnz)
      throw FileFormatError(file, line.number, 1,
                            "more entries than the " + std::to_string(nnz) + " declared");
    const Index rc = t.column();
    const Index i = t.take_index("a row (1-based)");
    const Index cc = t.column();
    const Index j = t.take_index("a column (1-based)");
    const Index vc = t.column();
    const Real v = t.take_real("a probability");
    t.expect_end("after the value");
    if (i < 1 || i > rows)
      throw FileFormatError(file, line.number, rc,
                            "row " + std::to_string(i) + " is outside 1.." + std::to_string(rows));
    if (j < 1 || j > cols)
      throw FileFormatError(
          file, line.number, cc,
          "column " + std::to_string(j) + " is outside 1.." + std::to_string(cols));
    if (!(v >= 0 && v <= 1))
      throw FileFormatError(file, line.number, vc,
                            "expected a probability in [0, 1], got " + t.last_token());
    entries.push_back({i - 1, static_cast<StateId>(j - 1), v, line.number});
  }
  if (static_cast<Index>(entries.size()) != nnz)
    throw FileFormatError(file, line.number, 0,
                          "the size line declares " + std::to_string(nnz) +
                              " entries, the file has " + std::to_string(entries.size()));
  return entries;
}

// The entries as CSR rows, each checked to sum to 1 (within the tolerance; normalised first if
// asked).
struct CsrRows {
  std::vector<Index> row_start;
  std::vector<StateId> column;
  std::vector<Real> value;
};
CsrRows to_rows(std::vector<Triplet> entries, Index rows, const std::vector<Index>& groups,
                const std::string& file, const ExplicitImportOptions& options) {
  std::stable_sort(entries.begin(), entries.end(), [](const Triplet& a, const Triplet& b) {
    return a.row != b.row ? a.row < b.row : a.column < b.column;
  });
  std::vector<Index> row_start(static_cast<std::size_t>(rows) + 1, 0);
  std::vector<StateId> column;
  std::vector<Real> value;
  column.reserve(entries.size());
  value.reserve(entries.size());
  std::vector<Real> sums(static_cast<std::size_t>(rows), 0);
  std::vector<Index> row_line(static_cast<std::size_t>(rows), 0);  // a line of the row, for errors
  for (std::size_t e = 0; e < entries.size(); ++e) {
    const auto& t = entries[e];
    if (e > 0 && entries[e - 1].row == t.row && entries[e - 1].column == t.column)
      throw FileFormatError(file, std::max(t.line, entries[e - 1].line), 0,
                            "entry (" + std::to_string(t.row + 1) + ", " +
                                std::to_string(t.column + 1) + ") is given twice (also at line " +
                                std::to_string(std::min(t.line, entries[e - 1].line)) + ")");
    sums[static_cast<std::size_t>(t.row)] += t.value;
    if (row_line[static_cast<std::size_t>(t.row)] == 0)
      row_line[static_cast<std::size_t>(t.row)] = t.line;
    if (t.value == 0) continue;
    ++row_start[static_cast<std::size_t>(t.row) + 1];
    column.push_back(t.column);
    value.push_back(t.value);
  }
  for (Index r = 0; r < rows; ++r) {
    row_start[static_cast<std::size_t>(r) + 1] += row_start[static_cast<std::size_t>(r)];
    const Real sum = sums[static_cast<std::size_t>(r)];
    // As for PRISM files (prism_transitions.cpp): normalize divides first, so any positive sum
    // passes; a sum above 1 within the tolerance is divided by itself below.
    if (!(options.normalize ? sum > 0 : std::abs(sum - 1) <= options.sum_tolerance)) {
      std::ostringstream msg;
      msg << "row " << r + 1 << " (a choice of state "
          << (std::upper_bound(groups.begin(), groups.end(), r) - groups.begin() - 1)
          << ") sums to " << round_trip(sum) << ", expected 1 (within "
          << round_trip(options.sum_tolerance) << ")";
      throw FileFormatError(file, std::max<Index>(1, row_line[static_cast<std::size_t>(r)]), 0,
                            msg.str());
    }
  }
  for (Index r = 0; r < rows; ++r) {
    const Real sum = sums[static_cast<std::size_t>(r)];
    if (!options.normalize && !(sum > 1 + kRowSumTolerance)) continue;
    for (Index e = row_start[static_cast<std::size_t>(r)];
         e < row_start[static_cast<std::size_t>(r) + 1]; ++e)
      value[static_cast<std::size_t>(e)] /= sum;
  }
  return {std::move(row_start), std::move(column), std::move(value)};
}

LabelledModel read_matrix_market_model(const std::filesystem::path& kernel_path,
                                       const std::filesystem::path& groups_path,
                                       const std::filesystem::path& labels,
                                       const ExplicitImportOptions& options) {
  std::vector<Index> groups = read_row_groups(groups_path);
  const Index n = static_cast<Index>(groups.size()) - 1;
  const std::string text = read_text(kernel_path);
  const std::string file = kernel_path.string();
  LineReader reader(text.data(), text.data() + text.size(), 1, file);
  Line line;
  read_banner(reader, line, file, "coordinate", "real");
  Tokens size(line, file);
  const Index rows = size.take_index("the number of rows (choices)");
  const Index cols_col = size.column();
  const Index cols = size.take_index("the number of columns (states)");
  const Index nnz = size.take_index("the number of entries");
  size.expect_end("after the size line");
  if (rows != groups.back())
    throw FileFormatError(file, line.number, 1,
                          "the matrix has " + std::to_string(rows) + " rows, the row groups (" +
                              groups_path.string() + ") give " + std::to_string(groups.back()) +
                              " choices");
  if (cols != n)
    throw FileFormatError(file, line.number, cols_col,
                          "the matrix has " + std::to_string(cols) +
                              " columns, the row groups give " + std::to_string(n) + " states");
  if (n > kMaxStates)
    throw FileFormatError(file, line.number, cols_col, "more states than 32-bit ids address");
  std::vector<Triplet> entries = read_triplets(reader, line, file, rows, cols, nnz);
  auto [row_start, column, value] = to_rows(std::move(entries), rows, groups, file, options);
  std::vector<ActionId> row_action(static_cast<std::size_t>(rows));
  Index max_choice = 0;
  for (Index s = 0; s < n; ++s)
    for (Index r = groups[static_cast<std::size_t>(s)]; r < groups[static_cast<std::size_t>(s) + 1];
         ++r) {
      row_action[static_cast<std::size_t>(r)] =
          static_cast<ActionId>(r - groups[static_cast<std::size_t>(s)]);
      max_choice = std::max(max_choice, r - groups[static_cast<std::size_t>(s)]);
    }
  LabelledModel m;
  m.kind = rows == n ? LabelledModelKind::Dtmc : LabelledModelKind::Mdp;
  m.kernel = std::make_shared<const TransitionKernel>(
      TransitionKernel::from_csr(n, max_choice + 1, std::move(groups), std::move(row_action),
                                 std::move(row_start), std::move(column), std::move(value)));
  if (!labels.empty())
    read_explicit_labels(labels, m);
  else
    m.initial_states = {0};
  return m;
}

namespace interchange_detail {

void write_matrix_market_files(const TransitionKernel& k, const std::filesystem::path& matrix,
                               const std::filesystem::path& row_groups, FileSet& files) {
  std::string m =
      "%%MatrixMarket matrix coordinate real general\n"
      "% libreach kernel: one row per choice (row groups in the companion file), "
      "one column per state\n";
  m += std::to_string(k.num_rows()) + " " + std::to_string(k.num_states()) + " " +
       std::to_string(k.num_nonzeros()) + "\n";
  char buf[64];
  const auto cols = k.columns();
  const auto vals = k.values();
  for (Index r = 0; r < k.num_rows(); ++r)
    for (Index e = k.row_begin(r); e < k.row_end(r); ++e) {
      m +=
          std::to_string(r + 1) + " " + std::to_string(cols[static_cast<std::size_t>(e)] + 1) + " ";
      auto res = std::to_chars(buf, buf + sizeof buf, vals[static_cast<std::size_t>(e)]);
      m.append(buf, res.ptr);
      m += '\n';
    }
  std::string g =
      "%%MatrixMarket matrix array integer general\n"
      "% libreach row groups: the first choice (0-based row) of each state, then the "
      "number of choices\n";
  g += std::to_string(k.num_states() + 1) + " 1\n";
  for (Index v : k.row_group_start())
    g += std::to_string(v) + "\n";
  AtomicFile& matrix_file = files.add(matrix);
  matrix_file.write(m);
  matrix_file.finish();
  AtomicFile& groups_file = files.add(row_groups);
  groups_file.write(g);
  groups_file.finish();
}

}  // namespace interchange_detail

void write_matrix_market(const TransitionKernel& k, const std::filesystem::path& matrix,
                         const std::filesystem::path& row_groups) {
  // Both files are written in full before either is named (atomic_file.h).
  interchange_detail::FileSet files({matrix, row_groups});
  interchange_detail::write_matrix_market_files(k, matrix, row_groups, files);
  files.commit();
}

}  // namespace reach
