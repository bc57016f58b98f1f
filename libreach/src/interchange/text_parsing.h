// SPDX-License-Identifier: Apache-2.0
// Line and token reading for the text model formats (PRISM/Storm explicit, Matrix Market),
// with 1-based line and column numbers for every error. Internal to libreach.
#pragma once

#include <charconv>
#include <cstring>
#include <string>
#include <string_view>

#include "reach/core/error.h"
#include "reach/core/types.h"

namespace reach::text {

struct Line {
  const char* begin = nullptr;  ///< first character
  const char* end = nullptr;    ///< one past the last (before "\r\n" or "\n")
  const char* next = nullptr;   ///< start of the following line
  Index number = 0;             ///< 1-based line number
  bool terminated = false;      ///< ended by a newline (not cut by the end of the buffer)
};

class LineReader {
 public:
  LineReader(const char* begin, const char* end, Index first_number, std::string file)
      : p_(begin), end_(end), number_(first_number), file_(std::move(file)) {}
  /// The next line; false at the end of the buffer.
  bool next(Line& line) {
    if (p_ >= end_) return false;
    const char* nl =
        static_cast<const char*>(std::memchr(p_, '\n', static_cast<std::size_t>(end_ - p_)));
    line.begin = p_;
    line.terminated = nl != nullptr;
    line.end = nl ? nl : end_;
    line.next = nl ? nl + 1 : end_;
    if (line.end > line.begin && line.end[-1] == '\r') --line.end;
    line.number = number_++;
    p_ = line.next;
    return true;
  }

 private:
  const char* p_;
  const char* end_;
  Index number_;
  std::string file_;
};

/// The index of the first byte of `s` that is not part of valid UTF-8 (overlong forms,
/// surrogates and code points above U+10FFFF included), or npos. Names read from files end up
/// in summary.json, which must be UTF-8 (issue 30: a .lab label made the write fail).
inline std::size_t invalid_utf8_at(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto b = static_cast<unsigned char>(s[i]);
    std::size_t n = 0;
    unsigned lo = 0x80, hi = 0xBF;  // the allowed range of the second byte
    if (b < 0x80) {
      ++i;
      continue;
    } else if (b >= 0xC2 && b <= 0xDF) {
      n = 1;
    } else if (b >= 0xE0 && b <= 0xEF) {
      n = 2;
      if (b == 0xE0) lo = 0xA0;  // overlong
      if (b == 0xED) hi = 0x9F;  // surrogates
    } else if (b >= 0xF0 && b <= 0xF4) {
      n = 3;
      if (b == 0xF0) lo = 0x90;  // overlong
      if (b == 0xF4) hi = 0x8F;  // above U+10FFFF
    } else {
      return i;
    }
    if (i + n >= s.size()) return i;  // cut short
    for (std::size_t k = 1; k <= n; ++k) {
      const auto c = static_cast<unsigned char>(s[i + k]);
      if (k == 1 ? (c < lo || c > hi) : (c < 0x80 || c > 0xBF)) return i;
    }
    i += n + 1;
  }
  return std::string_view::npos;
}

/// Why `name` (a label or action name from a file) cannot be used, or "" if it can: it must be
/// UTF-8 text without control characters or double quotes (properties quote label names).
inline std::string name_problem(std::string_view name, const char* what) {
  if (const auto at = invalid_utf8_at(name); at != std::string_view::npos)
    return std::string("the ") + what + " is not valid UTF-8 (byte " + std::to_string(at + 1) +
           " of it)";
  for (std::size_t i = 0; i < name.size(); ++i) {
    const auto c = static_cast<unsigned char>(name[i]);
    if (c < 0x20 || c == 0x7F)
      return std::string("a ") + what + " cannot contain control characters (byte " +
             std::to_string(i + 1) + " of it)";
    if (c == '"') return std::string("a ") + what + " cannot contain '\"'";
  }
  return {};
}

inline bool is_blank_char(char c) {
  return c == ' ' || c == '\t' || c == '\r';
}

/// Whitespace-separated tokens of one line.
class Tokens {
 public:
  Tokens(const Line& line, const std::string& file) : line_(line), p_(line.begin), file_(file) {
    skip();
  }
  bool at_end() const { return p_ >= line_.end; }
  /// 1-based column of the next token.
  Index column() const { return static_cast<Index>(p_ - line_.begin) + 1; }
  std::string_view peek_word() const {
    const char* q = p_;
    while (q < line_.end && !is_blank_char(*q))
      ++q;
    return {p_, static_cast<std::size_t>(q - p_)};
  }
  std::string_view take_word() {
    auto w = peek_word();
    last_ = w;
    p_ += w.size();
    skip();
    return w;
  }
  /// The rest of the line (from the next token).
  std::string_view rest() const { return {p_, static_cast<std::size_t>(line_.end - p_)}; }
  std::string last_token() const { return std::string(last_); }

  /// A non-negative integer token.
  Index take_index(const char* what) {
    Index v = -1;
    const char* start = p_;
    if (at_end()) fail_here(std::string("expected ") + what + ", got the end of the line");
    auto r = std::from_chars(p_, line_.end, v);
    if (r.ec != std::errc() || v < 0 || (r.ptr < line_.end && !is_blank_char(*r.ptr)))
      fail_here(std::string("expected ") + what + " (a non-negative integer), got '" +
                std::string(peek_word()) + "'");
    last_ = {start, static_cast<std::size_t>(r.ptr - start)};
    p_ = r.ptr;
    skip();
    return v;
  }
  /// "INDEX:" (the colon may follow after spaces).
  Index take_index_colon(const char* what) {
    Index v = -1;
    const char* start = p_;
    auto r = std::from_chars(p_, line_.end, v);
    const char* q = r.ptr;
    while (r.ec == std::errc() && q < line_.end && is_blank_char(*q))
      ++q;
    if (r.ec != std::errc() || v < 0 || q >= line_.end || *q != ':')
      fail_here(std::string("expected ") + what + ", got '" + std::string(peek_word()) + "'");
    last_ = {start, static_cast<std::size_t>(r.ptr - start)};
    p_ = q + 1;
    skip();
    return v;
  }
  Real take_real(const char* what) {
    Real v = 0;
    const char* start = p_;
    if (at_end()) fail_here(std::string("expected ") + what + ", got the end of the line");
    auto r = std::from_chars(p_, line_.end, v);
    if (r.ec != std::errc() || (r.ptr < line_.end && !is_blank_char(*r.ptr)))
      fail_here(std::string("expected ") + what + " (a number), got '" + std::string(peek_word()) +
                "'");
    last_ = {start, static_cast<std::size_t>(r.ptr - start)};
    p_ = r.ptr;
    skip();
    return v;
  }
  void expect_end(const char* context) {
    if (!at_end())
      fail_here(std::string("unexpected '") + std::string(peek_word()) + "' " + context);
  }
  [[noreturn]] void fail_here(const std::string& message) const {
    throw FileFormatError(file_, line_.number, column(), message);
  }

 private:
  void skip() {
    while (p_ < line_.end && is_blank_char(*p_))
      ++p_;
  }
  Line line_;
  const char* p_;
  const std::string& file_;
  std::string_view last_;
};

}  // namespace reach::text
