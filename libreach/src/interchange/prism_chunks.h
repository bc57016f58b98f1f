// SPDX-License-Identifier: Apache-2.0
// Internals of the .tra reader: how the file is cut into chunks (prism_chunks.cpp) and what
// each chunk records in the two passes (prism_transitions.cpp).
#pragma once

#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "explicit_files.h"
#include "text_parsing.h"

namespace reach::detail {

struct Key {
  Index state = -1;
  Index choice = -1;
  bool operator==(const Key&) const = default;
};

struct Chunk {
  Index begin = 0, end = 0;  // byte range
  Index first_line = 0;      // 1-based line number of its first line
  // Pass 1:
  Index lines = 0;    // text lines
  Index entries = 0;  // transition lines
  Index rows = 0;     // choices
  Key first_key, last_key;
  // Offsets (prefix sums):
  Index entry_offset = 0, row_offset = 0;
  // Pass 2:
  Index max_choice = -1;
  Real largest_deviation = 0;
  Index scaled_down = 0;           // choices above 1 within the tolerance, divided by their sum
  std::vector<std::string> names;  // action names met, in order
  std::vector<std::uint32_t> row_name;  // per row of the chunk, index into names (-1: Storm)
  bool any_name = false;                // a line names its action
  std::exception_ptr error;
};

struct TraLayout {
  ExplicitFormat format = ExplicitFormat::Prism;
  LabelledModelKind kind = LabelledModelKind::Mdp;
  // PRISM header counts (-1 for Storm) and the columns they were at.
  Index header_states = -1, header_choices = -1, header_entries = -1;
  Index col_states = 0, col_choices = 0, col_entries = 0;
  Index body_begin = 0;  // byte offset of the first body line
  Index body_line = 1;   // its line number
};

/// The first line: PRISM's counts or Storm's model type (`requested` may force one).
TraLayout read_header(const InputFile& file, ExplicitFormat requested);
/// The (state, choice) of a line, without checking it; nullopt for blank or malformed lines.
std::optional<Key> peek_key(const text::Line& line, LabelledModelKind kind);
bool is_blank(const text::Line& line);
/// Chunks of about `chunk_bytes`, each ending at a choice boundary.
std::vector<Chunk> cut_chunks(const InputFile& file, const TraLayout& layout, Index chunk_bytes);

}  // namespace reach::detail
