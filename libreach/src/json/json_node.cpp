// SPDX-License-Identifier: Apache-2.0
#include "reach/json/json_node.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <functional>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "reach/core/error.h"

namespace reach {

namespace {

std::string escape_pointer_token(std::string_view key) {
  std::string out;
  for (char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

std::string type_phrase(const nlohmann::json& v) {
  switch (v.type()) {
    case nlohmann::json::value_t::null:
      return "null";
    case nlohmann::json::value_t::object:
      return "an object";
    case nlohmann::json::value_t::array:
      return "an array";
    case nlohmann::json::value_t::string:
      return "the string " + v.dump();
    case nlohmann::json::value_t::boolean:
      return v.get<bool>() ? "true" : "false";
    default:
      return v.dump();
  }
}

std::string join(std::initializer_list<std::string_view> a,
                 std::initializer_list<std::string_view> b = {}) {
  std::string out;
  for (auto list : {a, b})
    for (auto s : list) {
      if (!out.empty()) out += ", ";
      out += s;
    }
  return out;
}

const nlohmann::json& null_value() {
  static const nlohmann::json null;
  return null;
}

// "line L, column C" of byte `offset` (from 0), which editors understand.
std::string line_column(std::string_view text, std::size_t offset) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

std::atomic<std::uint64_t> g_max_load_bytes{JsonDocument::kDefaultMaxLoadBytes};

std::string file_kind(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

[[noreturn]] void refuse_size(const std::string& name, const std::string& size,
                              std::uint64_t max_bytes) {
  std::ostringstream limit;
  limit << max_bytes << " bytes";
  if (max_bytes >= (1u << 20))
    limit << " (" << static_cast<double>(max_bytes) / (1u << 20) << " MiB)";
  throw IoError("cannot read " + name + ": it is " + size + ", over the limit of " + limit.str() +
                " for a spec file (raise it with reach's --max-spec-size BYTES)");
}

struct FdCloser {
  int fd;
  ~FdCloser() { ::close(fd); }
};

// The whole of a regular file of at most max_bytes (open_regular_file's checks).
std::string read_regular_file(const std::filesystem::path& path, std::uint64_t max_bytes) {
  const std::string name = path.string();
  const RegularFile file = open_regular_file(path, "a spec file");
  const int fd = file.fd;
  const FdCloser closer{fd};
  const std::uint64_t size = file.size;
  if (size > max_bytes) refuse_size(name, std::to_string(size) + " bytes", max_bytes);
  std::string text;
  text.reserve(static_cast<std::size_t>(size));
  char buffer[1 << 16];
  for (;;) {
    const ssize_t got = ::read(fd, buffer, sizeof buffer);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw IoError("cannot read " + name + ": " + std::strerror(errno));
    if (got == 0) return text;
    text.append(buffer, static_cast<std::size_t>(got));
    // The file may have grown since fstat().
    if (text.size() > max_bytes)
      refuse_size(name, "more than " + std::to_string(max_bytes) + " bytes", max_bytes);
  }
}

}  // namespace

// The type is checked before open(), which waits for a writer on a FIFO; O_NONBLOCK and
// fstat() cover a path replaced in between.
RegularFile open_regular_file(const std::filesystem::path& path, std::string_view what) {
  const std::string name = path.string();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  // A directory would read as empty text: say what it is.
  if (std::filesystem::is_directory(status))
    throw IoError("cannot read " + name + ": it is a directory, not " + std::string(what));
  struct stat st {};
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status) &&
      ::stat(name.c_str(), &st) == 0)
    throw IoError("cannot read " + name + ": it is " + file_kind(st.st_mode) +
                  ", not a regular file");
  const int fd = ::open(name.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0)
    throw IoError("cannot read " + name + ": no such file or not readable (" +
                  std::strerror(errno) + ")");
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw IoError("cannot read " + name + ": it is " + file_kind(st.st_mode) +
                  ", not a regular file");
  }
  return {fd, static_cast<std::uint64_t>(st.st_size)};
}

JsonNode::JsonNode()
    : value_(&null_value()), file_(std::make_shared<const std::string>()), pointer_() {}

JsonNode::JsonNode(const nlohmann::json& value, std::shared_ptr<const std::string> file,
                   std::string pointer, std::shared_ptr<const nlohmann::json> document)
    : value_(&value),
      file_(std::move(file)),
      pointer_(std::move(pointer)),
      document_(std::move(document)) {}

void JsonNode::fail(const std::string& message) const {
  throw SpecError(*file_, pointer_, message);
}

void JsonNode::fail_expected(const std::string& expected) const {
  std::string got = type_phrase(*value_);
  if (got.size() > 60) got = got.substr(0, 57) + "...";
  fail("expected " + expected + ", got " + got);
}

void JsonNode::require_fields(std::initializer_list<std::string_view> required,
                              std::initializer_list<std::string_view> optional) const {
  if (!is_object()) fail_expected("an object with fields " + join(required, optional));
  for (auto key : required)
    if (!value_->contains(key)) fail("missing required field '" + std::string(key) + "'");
  for (const auto& [key, v] : value_->items()) {
    bool known = false;
    for (auto list : {required, optional})
      for (auto k : list)
        known = known || k == key;
    if (!known)
      JsonNode(v, file_, pointer_ + "/" + escape_pointer_token(key), document_)
          .fail("unknown field '" + key + "' (allowed here: " + join(required, optional) + ")");
  }
}

JsonNode JsonNode::at(std::string_view key) const {
  if (!is_object()) fail_expected("an object");
  auto it = value_->find(key);
  if (it == value_->end()) fail("missing required field '" + std::string(key) + "'");
  return JsonNode(*it, file_, pointer_ + "/" + escape_pointer_token(key), document_);
}

std::optional<JsonNode> JsonNode::find(std::string_view key) const {
  if (!is_object()) fail_expected("an object");
  auto it = value_->find(key);
  if (it == value_->end()) return std::nullopt;
  return JsonNode(*it, file_, pointer_ + "/" + escape_pointer_token(key), document_);
}

bool JsonNode::contains(std::string_view key) const {
  return is_object() && value_->contains(key);
}

JsonNode JsonNode::at(std::size_t i) const {
  if (!is_array()) fail_expected("an array");
  if (i >= value_->size())
    fail("index " + std::to_string(i) + " out of range (size " + std::to_string(value_->size()) +
         ")");
  return JsonNode((*value_)[i], file_, pointer_ + "/" + std::to_string(i), document_);
}

std::size_t JsonNode::array_size() const {
  if (!is_array()) fail_expected("an array");
  return value_->size();
}

std::string JsonNode::as_string() const {
  if (!is_string()) fail_expected("a string");
  return value_->get<std::string>();
}

bool JsonNode::as_bool() const {
  if (!value_->is_boolean()) fail_expected("true or false");
  return value_->get<bool>();
}

Real JsonNode::as_real() const {
  if (!is_number()) fail_expected("a number");
  auto v = value_->get<Real>();
  if (!std::isfinite(v)) fail_expected("a finite number");
  return v;
}

Real JsonNode::as_probability() const {
  if (!is_number()) fail_expected("a probability (a number in [0, 1])");
  auto v = value_->get<Real>();
  if (!(v >= 0 && v <= 1)) fail_expected("a probability (a number in [0, 1])");
  return v;
}

Index JsonNode::as_integer(Index lo, Index hi) const {
  std::ostringstream expected;
  expected << "an integer";
  if (lo != std::numeric_limits<Index>::min() && hi != std::numeric_limits<Index>::max())
    expected << " in [" << lo << ", " << hi << "]";
  else if (lo != std::numeric_limits<Index>::min())
    expected << " >= " << lo;
  else if (hi != std::numeric_limits<Index>::max())
    expected << " <= " << hi;
  Index v = 0;
  if (value_->is_number_integer()) {
    if (value_->is_number_unsigned() &&
        value_->get<std::uint64_t>() >
            static_cast<std::uint64_t>(std::numeric_limits<Index>::max()))
      fail_expected(expected.str());
    v = value_->get<Index>();
  } else if (value_->is_number_float()) {
    double d = value_->get<double>();
    if (!(std::floor(d) == d && std::abs(d) < 9.0e15)) fail_expected(expected.str());
    v = static_cast<Index>(d);
  } else {
    fail_expected(expected.str());
  }
  if (v < lo || v > hi) fail_expected(expected.str());
  return v;
}

namespace {

// Tracks where the parser is (for JSON pointers in messages) and refuses duplicate keys, which
// nlohmann::json would otherwise accept silently, keeping the last.
class PointerTracker {
 public:
  explicit PointerTracker(const std::string& file) : file_(file) {}

  bool operator()(int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    switch (event) {
      case E::object_start:
      case E::array_start:
        element_begins();
        frames_.push_back({event == E::array_start, {}, {}, 0});
        break;
      case E::key: {
        Frame& top = frames_.back();
        top.key = parsed.get<std::string>();
        top.has_key = true;
        if (!top.keys.insert(top.key).second)
          throw SpecError(file_, pointer(),
                          "duplicate key '" + top.key + "' (a key may appear once in an object)");
        break;
      }
      case E::value:
        element_begins();
        break;
      case E::object_end:
      case E::array_end:
        frames_.pop_back();
        break;
    }
    return true;
  }

  /// The pointer of the value being parsed.
  std::string pointer() const {
    std::string out;
    for (const Frame& f : frames_) {
      if (f.is_array) {
        if (f.index > 0) out += "/" + std::to_string(f.index - 1);
      } else if (f.has_key) {
        out += "/" + escape_pointer_token(f.key);
      }
    }
    return out;
  }

 private:
  struct Frame {
    bool is_array = false;
    std::set<std::string> keys;
    std::string key;
    std::size_t index = 0;  ///< arrays: elements begun so far
    bool has_key = false;
  };
  void element_begins() {
    if (!frames_.empty() && frames_.back().is_array) ++frames_.back().index;
  }
  const std::string& file_;
  std::vector<Frame> frames_;
};

}  // namespace

JsonDocument JsonDocument::parse(std::string_view text, std::string name) {
  JsonDocument doc;
  doc.file_ = std::make_shared<const std::string>(std::move(name));
  doc.text_ = std::make_shared<const std::string>(text);
  // nlohmann's parser ends the input at a NUL byte, so what follows one was never read.
  if (const auto nul = text.find('\0'); nul != std::string_view::npos)
    throw SpecError(*doc.file_, "",
                    "invalid JSON at " + line_column(text, nul) +
                        ": a NUL byte (a JSON text holds none; in a string write \\u0000)");
  PointerTracker tracker(*doc.file_);
  // The tracker sees the parser's events through a SAX handler around nlohmann's DOM builder:
  // nlohmann's callback parser rescans an object's members at the end of each member, which is
  // quadratic in their number (200 000 named sets took minutes; issue 30).
  using json = nlohmann::json;
  using E = json::parse_event_t;
  struct Sax {
    bool event(E e, json&& parsed = json()) { return tracker(0, e, parsed); }
    bool null() { return event(E::value) && dom.null(); }
    bool boolean(bool v) { return event(E::value) && dom.boolean(v); }
    bool number_integer(json::number_integer_t v) {
      return event(E::value) && dom.number_integer(v);
    }
    bool number_unsigned(json::number_unsigned_t v) {
      return event(E::value) && dom.number_unsigned(v);
    }
    bool number_float(json::number_float_t v, const json::string_t& s) {
      return event(E::value) && dom.number_float(v, s);
    }
    bool string(json::string_t& v) { return event(E::value) && dom.string(v); }
    bool binary(json::binary_t& v) { return event(E::value) && dom.binary(v); }
    bool start_object(std::size_t n) { return event(E::object_start) && dom.start_object(n); }
    bool key(json::string_t& k) { return event(E::key, json(k)) && dom.key(k); }
    bool end_object() { return event(E::object_end) && dom.end_object(); }
    bool start_array(std::size_t n) { return event(E::array_start) && dom.start_array(n); }
    bool end_array() { return event(E::array_end) && dom.end_array(); }
    bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& e) {
      if (const auto* p = dynamic_cast<const json::parse_error*>(&e)) throw *p;
      if (const auto* o = dynamic_cast<const json::out_of_range*>(&e)) throw *o;
      throw e;
    }
    PointerTracker& tracker;
    nlohmann::detail::json_sax_dom_parser<json> dom;
  };
  try {
    json parsed;
    Sax sax{tracker, nlohmann::detail::json_sax_dom_parser<json>(parsed)};
    json::sax_parse(text, &sax);
    doc.value_ = std::make_shared<const nlohmann::json>(std::move(parsed));
  } catch (const nlohmann::json::parse_error& e) {
    // nlohmann counts bytes from 1.
    std::string what = e.what();
    auto pos = what.find("syntax error");
    throw SpecError(*doc.file_, "",
                    "invalid JSON at " + line_column(text, e.byte > 0 ? e.byte - 1 : 0) + ": " +
                        (pos == std::string::npos ? what : what.substr(pos)));
  } catch (const nlohmann::json::out_of_range& e) {
    // A number beyond the range of a double (1e400).
    std::string what = e.what();
    auto pos = what.find("number overflow");
    throw SpecError(*doc.file_, tracker.pointer(),
                    "expected a number within the range of a double (about 1.8e308): " +
                        (pos == std::string::npos ? what : what.substr(pos)));
  }
  return doc;
}

JsonDocument JsonDocument::from_value(nlohmann::json value, std::string name) {
  JsonDocument doc;
  doc.file_ = std::make_shared<const std::string>(std::move(name));
  doc.text_ = std::make_shared<const std::string>(
      value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  doc.value_ = std::make_shared<const nlohmann::json>(std::move(value));
  return doc;
}

JsonDocument JsonDocument::load(const std::filesystem::path& path, std::uint64_t max_bytes) {
  return parse(read_regular_file(path, max_bytes), path.string());
}

JsonDocument JsonDocument::load(const std::filesystem::path& path) {
  return load(path, max_load_bytes());
}

std::uint64_t JsonDocument::max_load_bytes() {
  return g_max_load_bytes.load();
}

void JsonDocument::set_max_load_bytes(std::uint64_t bytes) {
  g_max_load_bytes.store(bytes);
}

}  // namespace reach
