// SPDX-License-Identifier: Apache-2.0
// The .tra's header and its cutting into chunks at choice boundaries (prism_chunks.h).
#include "prism_chunks.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstring>

#include "reach/core/error.h"

namespace reach::detail {

using text::Line;
using text::LineReader;

namespace {
bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r';
}

// The header's count of transitions against the file's size, before any work (issue 30:
// "1000000000 1000000000 1000000000" and one line). A transition line takes at least 8 bytes
// ("0 0 0 1\n"; 6 for a DTMC's "0 0 1\n"), the last one 1 less without its newline. (The
// header's state count allocates nothing beyond the choices the file has: prism_transitions.)
void check_header_fits(const InputFile& file, const TraLayout& h) {
  const Index body = file.size() - h.body_begin;
  const bool mdp = h.kind == LabelledModelKind::Mdp;
  const Index line_bytes = mdp ? 8 : 6;
  const Index fit = (body + 1) / line_bytes;
  if (fit == 0 || h.header_entries <= fit) return;  // no line at all: "found none" later
  throw FileFormatError(
      file.path(), 1, h.col_entries,
      "the header declares " + std::to_string(h.header_entries) + " transitions, but the " +
          std::to_string(body) + " bytes after it hold at most " + std::to_string(fit) +
          " (a line " + (mdp ? "\"i k j p\"" : "\"i j p\"") + " takes at least " +
          std::to_string(line_bytes) + " bytes: a wrong count, or lines cut short)");
}
}  // namespace

TraLayout read_header(const InputFile& file, ExplicitFormat requested) {
  std::vector<char> buf;
  file.read(0, std::min<Index>(file.size(), 4096), buf);
  LineReader reader(buf.data(), buf.data() + buf.size(), 1, file.path());
  Line line;
  if (!reader.next(line))
    throw FileFormatError(
        file.path(), 1, 0,
        "the file is empty: expected a header line (\"n c m\" for PRISM, \"mdp\" for Storm)");
  if (line.begin == line.end)
    throw FileFormatError(
        file.path(), 1, 0,
        "the first line is blank: expected a header line (\"n c m\" for PRISM, \"mdp\" for "
        "Storm)");
  if (!line.terminated && buf.size() < static_cast<std::size_t>(file.size()))
    throw FileFormatError(file.path(), 1, 0,
                          "the first line is longer than 4096 bytes: expected a header");
  TraLayout out;
  text::Tokens tok(line, file.path());
  auto word = tok.peek_word();
  const bool storm = !word.empty() && std::isalpha(static_cast<unsigned char>(word[0]));
  if (storm) {
    if (requested == ExplicitFormat::Prism)
      tok.fail_here("expected PRISM's header \"states choices transitions\", got '" +
                    std::string(word) + "' (a Storm file? use format storm or auto)");
    out.format = ExplicitFormat::Storm;
    if (word == "mdp")
      out.kind = LabelledModelKind::Mdp;
    else if (word == "dtmc")
      out.kind = LabelledModelKind::Dtmc;
    else if (word == "ctmc" || word == "ma" || word == "ctmdp")
      tok.fail_here("model type '" + std::string(word) +
                    "' is continuous-time; only mdp and dtmc are supported");
    else
      tok.fail_here("expected the model type mdp or dtmc, got '" + std::string(word) + "'");
    tok.take_word();
    tok.expect_end("after the model type");
  } else {
    if (requested == ExplicitFormat::Storm)
      tok.fail_here("expected Storm's model type line (mdp or dtmc)");
    out.format = ExplicitFormat::Prism;
    out.col_states = tok.column();
    out.header_states = tok.take_index("the number of states");
    out.col_choices = tok.column();
    const Index second = tok.take_index("the number of choices (MDP) or transitions (DTMC)");
    if (tok.at_end()) {
      out.kind = LabelledModelKind::Dtmc;
      out.col_entries = out.col_choices;
      out.header_entries = second;
      out.header_choices = out.header_states;
    } else {
      out.kind = LabelledModelKind::Mdp;
      out.header_choices = second;
      out.col_entries = tok.column();
      out.header_entries = tok.take_index("the number of transitions");
      tok.expect_end("after the header \"states choices transitions\"");
    }
    if (out.header_states < 1)
      throw FileFormatError(file.path(), 1, out.col_states, "expected at least 1 state");
    if (out.header_states > kMaxStates)
      throw FileFormatError(
          file.path(), 1, out.col_states,
          "more states than 32-bit state ids address (" + std::to_string(kMaxStates) + ")");
  }
  out.body_begin = static_cast<Index>(line.next - buf.data());  // just past the newline
  out.body_line = 2;
  if (!storm) check_header_fits(file, out);
  return out;
}

// The key of a line without checking it (pass 1 and chunk cuts); nullopt for blank or
// malformed lines (pass 2 reports those).
std::optional<Key> peek_key(const Line& line, LabelledModelKind kind) {
  const char* p = line.begin;
  const char* e = line.end;
  auto uint_at = [&](Index& v) {
    while (p < e && is_space(*p))
      ++p;
    auto r = std::from_chars(p, e, v);
    if (r.ec != std::errc() || v < 0) return false;
    p = r.ptr;
    return true;
  };
  Key k;
  if (!uint_at(k.state)) return std::nullopt;
  k.choice = 0;
  if (kind == LabelledModelKind::Mdp && !uint_at(k.choice)) return std::nullopt;
  return k;
}

bool is_blank(const Line& line) {
  for (const char* p = line.begin; p < line.end; ++p)
    if (!is_space(*p)) return false;
  return true;
}

// Chunk boundaries: about every `chunk_bytes`, moved forward to the first line that starts a
// new choice, so every choice lies in one chunk. (A malformed line also ends a chunk: pass 2
// reports it.)
std::vector<Chunk> cut_chunks(const InputFile& file, const TraLayout& layout, Index chunk_bytes) {
  std::vector<Index> cuts{layout.body_begin};
  std::vector<char> buf;
  Index pos = layout.body_begin + chunk_bytes;
  while (pos < file.size()) {
    Index window = std::max<Index>(Index{1} << 16, chunk_bytes / 16);
    Index cut = -1;
    for (;;) {
      file.read(pos, window, buf);
      const bool eof = pos + static_cast<Index>(buf.size()) >= file.size();
      const char* b = buf.data();
      const char* nl = static_cast<const char*>(std::memchr(b, '\n', buf.size()));
      bool partial = nl == nullptr;
      if (nl != nullptr) {
        // From the first whole line on, the first line whose key differs from the line before.
        LineReader reader(nl + 1, b + buf.size(), 0, file.path());
        std::optional<Key> previous;
        Line line;
        while (reader.next(line)) {
          if (!line.terminated && !eof) {
            partial = true;
            break;
          }
          auto key = peek_key(line, layout.kind);
          if (!key && is_blank(line)) continue;
          if (!key || (previous && !(*key == *previous))) {
            cut = pos + static_cast<Index>(line.begin - b);
            break;
          }
          previous = key;
        }
        if (cut >= 0) break;
        partial = true;
      }
      if (eof || !partial) break;
      window *= 2;  // one choice longer than the window: look further
    }
    if (cut < 0) break;  // the rest of the file is one choice
    cuts.push_back(cut);
    pos = cut + chunk_bytes;
  }
  cuts.push_back(file.size());
  std::vector<Chunk> chunks;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i)
    if (cuts[i + 1] > cuts[i]) {
      Chunk c;
      c.begin = cuts[i];
      c.end = cuts[i + 1];
      chunks.push_back(std::move(c));
    }
  return chunks;
}

// Runs body(i) for i in [0, n) on `threads` threads, each with its own buffer.
}  // namespace reach::detail
