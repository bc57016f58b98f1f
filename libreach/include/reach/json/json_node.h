// SPDX-License-Identifier: Apache-2.0
// Reading problem specifications with errors a user can act on.
//
// JsonNode wraps a value of a parsed document together with the file name and its JSON pointer
// (RFC 6901). Every accessor checks the type and range it needs and, on failure, throws
// SpecError "FILE: at /objective/horizon: expected an integer >= 0, got -1".
// require_fields() rejects unknown keys, naming the ones allowed.
#pragma once

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include <nlohmann/json.hpp>

#include "reach/core/types.h"

namespace reach {

class JsonNode {
 public:
  /// A null node of no file (placeholder before a spec is read).
  JsonNode();
  /// `document` keeps the parsed text alive while any node of it is held (specs are read in
  /// one stage and built in the next).
  JsonNode(const nlohmann::json& value, std::shared_ptr<const std::string> file,
           std::string pointer, std::shared_ptr<const nlohmann::json> document = nullptr);

  const nlohmann::json& raw() const { return *value_; }
  const std::string& pointer() const { return pointer_; }
  const std::string& file() const { return *file_; }
  /// Throws SpecError at this node with `message`.
  [[noreturn]] void fail(const std::string& message) const;
  /// Throws SpecError "expected EXPECTED, got <short rendering of this value>".
  [[noreturn]] void fail_expected(const std::string& expected) const;

  bool is_object() const { return value_->is_object(); }
  bool is_array() const { return value_->is_array(); }
  bool is_string() const { return value_->is_string(); }
  bool is_number() const { return value_->is_number(); }

  /// This node must be an object whose keys are all in `allowed` (and include `required`).
  void require_fields(std::initializer_list<std::string_view> required,
                      std::initializer_list<std::string_view> optional = {}) const;
  /// Member `key` of an object; missing -> "missing required field 'key'".
  JsonNode at(std::string_view key) const;
  std::optional<JsonNode> find(std::string_view key) const;
  bool contains(std::string_view key) const;
  /// Element i of an array.
  JsonNode at(std::size_t i) const;
  /// Number of elements of an array (fails if not an array).
  std::size_t array_size() const;

  std::string as_string() const;
  bool as_bool() const;
  Real as_real() const;
  /// Finite number in [0, 1].
  Real as_probability() const;
  /// Integer in [lo, hi].
  Index as_integer(Index lo = std::numeric_limits<Index>::min(),
                   Index hi = std::numeric_limits<Index>::max()) const;
  /// The enumerator named by this string, from a table of {name, value} pairs (so every
  /// choice is an enum class and a missing case is a compiler warning at the switch).
  template <class Enum, std::size_t N>
  Enum as_enum(const std::pair<std::string_view, Enum> (&table)[N]) const {
    if (is_string()) {
      const auto s = value_->get<std::string>();
      for (const auto& [name, value] : table)
        if (name == s) return value;
    }
    std::string expected = "one of ";
    for (std::size_t i = 0; i < N; ++i)
      expected += (i ? ", \"" : "\"") + std::string(table[i].first) + "\"";
    fail_expected(expected);
  }

 private:
  const nlohmann::json* value_;
  std::shared_ptr<const std::string> file_;
  std::string pointer_;
  std::shared_ptr<const nlohmann::json> document_;
};

/// An open regular file: its descriptor (the caller closes it) and size at open.
struct RegularFile {
  int fd = -1;
  std::uint64_t size = 0;
};
/// Opens `path` for reading if it is a regular file; a directory, FIFO, device or socket is
/// refused with IoError before it is opened (open() of a FIFO waits for a writer), and the
/// descriptor is checked again (a path replaced in between). `what` names what the file is
/// for in the directory message, e.g. "a spec file".
RegularFile open_regular_file(const std::filesystem::path& path, std::string_view what);

/// A parsed document that owns its JSON value; root() is valid while it lives.
class JsonDocument {
 public:
  /// The default of max_load_bytes(): a spec describes its model by parameters, so a file this
  /// large is far more likely a mistake (a device, a log) than a spec.
  static constexpr std::uint64_t kDefaultMaxLoadBytes = std::uint64_t{64} << 20;  // 64 MiB
  /// Parses `path`; unreadable files throw IoError, syntax errors throw SpecError with the line
  /// and column. Only a regular file is read (a FIFO, a device or a socket is refused with
  /// IoError before it is opened), and one over `max_bytes` is refused with IoError.
  static JsonDocument load(const std::filesystem::path& path, std::uint64_t max_bytes);
  /// load(path, max_load_bytes()).
  static JsonDocument load(const std::filesystem::path& path);
  /// The process-wide limit of load(path); the reach command sets it from --max-spec-size.
  static std::uint64_t max_load_bytes();
  static void set_max_load_bytes(std::uint64_t bytes);
  /// Parses text (for tests and embedded specs), `name` standing for the file in messages.
  static JsonDocument parse(std::string_view text, std::string name);
  /// A document built in memory (the CLI's --prism spec), without a text round trip: its
  /// strings may hold bytes that are not UTF-8 (file names), which JSON text cannot. text() is
  /// its dump, such bytes replaced by U+FFFD.
  static JsonDocument from_value(nlohmann::json value, std::string name);

  JsonNode root() const { return JsonNode(*value_, file_, "", value_); }
  /// The whole text, for provenance hashes.
  const std::string& text() const { return *text_; }

 private:
  std::shared_ptr<const nlohmann::json> value_;
  std::shared_ptr<const std::string> file_;
  std::shared_ptr<const std::string> text_;
};

}  // namespace reach
