// SPDX-License-Identifier: Apache-2.0
// Every way a spec can be wrong, one file each in tests/spec_errors/: NAME.json must be rejected
// with a SpecError whose message contains the text in NAME.expected (file, pointer, expectation).
#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "../support/load.h"
#include "reach/core/error.h"

namespace fs = std::filesystem;
using namespace reach;

TEST_CASE("Each malformed spec is rejected with its expected message", "[io][spec][errors]") {
  const fs::path dir = fs::path(REACH_SOURCE_DIR) / "tests" / "spec_errors";
  Index cases = 0;
  test::load_built_plugins();  // the same messages whatever the order of the files
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    if (const std::string missing =
            test::missing_plugin(test::read_text(entry.path()), entry.path().filename().string());
        !missing.empty()) {
      WARN(entry.path().filename().string()
           << ": skipped, plugin '" << missing << "' was not built");
      continue;
    }
    fs::path expected_file = entry.path();
    expected_file.replace_extension(".expected");
    REQUIRE(fs::exists(expected_file));
    std::ifstream in(expected_file);
    std::string expected;
    std::getline(in, expected);
    INFO(entry.path().filename().string());
    try {
      test::load_file(entry.path());
      FAIL("accepted a malformed spec: " << entry.path());
    } catch (const SpecError& e) {
      CHECK_THAT(e.what(), Catch::Matchers::Contains(expected));
      CHECK_THAT(e.what(), Catch::Matchers::StartsWith(entry.path().string()));
    }
    ++cases;
  }
  CHECK(cases >= 100);
}

// `reach check` builds without the kernel (BuildOptions::build_kernel = false). Issue 29: it said
// "spec is valid" for specs that `reach solve` refuses (a target with no cell centre, a target
// outside a random safe set). Every malformed spec must be refused by the check as well, with the
// same message (the explicit kernels' rows are validated while the model is built, so none is
// left to the kernel).
TEST_CASE("reach check refuses every malformed spec that solve refuses", "[io][spec][errors]") {
  const fs::path dir = fs::path(REACH_SOURCE_DIR) / "tests" / "spec_errors";
  test::load_built_plugins();
  BuildOptions check_only;
  check_only.build_kernel = false;
  Index cases = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".json") continue;
    if (!test::missing_plugin(test::read_text(entry.path()), name).empty()) continue;
    fs::path expected_file = entry.path();
    expected_file.replace_extension(".expected");
    std::ifstream in(expected_file);
    std::string expected;
    std::getline(in, expected);
    INFO(name);
    try {
      test::load_file(entry.path(), check_only);
      FAIL_CHECK("reach check accepted a spec that solve refuses: " << name);
    } catch (const SpecError& e) {
      CHECK_THAT(e.what(), Catch::Matchers::Contains(expected));
    }
    ++cases;
  }
  CHECK(cases >= 100);
}

TEST_CASE("spec_version 1 is this format, and a missing key means 1", "[io][spec]") {
  // The same spec as spec_errors/spec_version_newer.json, at version 1 and without the key.
  std::ifstream in(fs::path(REACH_SOURCE_DIR) / "tests" / "spec_errors" /
                   "spec_version_newer.json");
  nlohmann::json spec = nlohmann::json::parse(in);
  spec["spec_version"] = 1;
  const auto with = test::load_json(spec, "v1.json");
  spec.erase("spec_version");
  const auto without = test::load_json(spec, "v.json");
  CHECK(with.built.problem->num_states() == 2);
  CHECK(without.built.problem->num_states() == 2);
  CHECK(kSpecVersion == 1);
}

TEST_CASE("A missing file is an IoError naming the file", "[io][spec][errors]") {
  CHECK_THROWS_WITH(test::load_file("/nonexistent/spec.json"),
                    Catch::Matchers::Contains("cannot read /nonexistent/spec.json"));
}

// Issue 30, item 16. nlohmann's parser stops at a NUL byte, so whatever followed it was never
// read: a JSON text holds no raw NUL (inside strings it is escaped as \u0000), so one is refused.
TEST_CASE("A raw NUL byte in a spec is refused with its line and column", "[io][spec][errors]") {
  const std::string text("{\"name\": \"a\"}\n\0{\"model\": 1}", 28);
  try {
    JsonDocument::parse(text, "nul.json");
    FAIL("accepted a NUL byte after the document");
  } catch (const SpecError& e) {
    // Hand count: the NUL is the first byte of line 2.
    CHECK_THAT(e.what(),
               Catch::Matchers::Contains("nul.json: at /: invalid JSON at line 2, column 1: "
                                         "a NUL byte"));
  }
}

namespace {

// A fresh directory under the system's temporary one, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() /
           ("reach-spec-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter()++));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  static int& counter() {
    static int n = 0;
    return n;
  }
};

}  // namespace

// open() of a FIFO waits for a writer (the run hung), and a device such as /dev/zero never ends
// (3.4 GB were read in 18 s): only regular files are read, and they are checked before opening.
TEST_CASE("A FIFO or a device given as a spec is refused before it is read", "[io][spec][errors]") {
  TempDir dir;
  const fs::path fifo = dir.path / "spec.json";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK_THROWS_WITH(JsonDocument::load(fifo),
                    Catch::Matchers::Contains("cannot read " + fifo.string() +
                                              ": it is a FIFO (named pipe), not a regular file"));
  CHECK_THROWS_AS(JsonDocument::load(fifo), IoError);
  CHECK_THROWS_WITH(JsonDocument::load("/dev/zero"),
                    Catch::Matchers::Contains(
                        "cannot read /dev/zero: it is a character device, not a regular file"));
}

TEST_CASE("A spec file larger than the limit is refused and the limit can be raised",
          "[io][spec][errors]") {
  TempDir dir;
  const fs::path file = dir.path / "big.json";
  {
    // A valid JSON text of 3000 bytes: {"description": "aaa...a"} (17 + 2980 + 3 bytes).
    std::ofstream out(file, std::ios::binary);
    out << "{\"description\": \"" << std::string(2980, 'a') << "\"}\n";
  }
  REQUIRE(fs::file_size(file) == 3000);
  CHECK(JsonDocument::kDefaultMaxLoadBytes == 64u << 20);
  CHECK_THROWS_WITH(JsonDocument::load(file, 2999),
                    Catch::Matchers::Contains("cannot read " + file.string() +
                                              ": it is 3000 bytes, over the limit of 2999 bytes"));
  CHECK_THROWS_AS(JsonDocument::load(file, 2999), IoError);
  CHECK(JsonDocument::load(file, 3000).root().at("description").as_string().size() == 2980);
  // load(path) uses the process-wide limit, which the reach command sets from --max-spec-size.
  const std::uint64_t before = JsonDocument::max_load_bytes();
  JsonDocument::set_max_load_bytes(100);
  CHECK_THROWS_WITH(JsonDocument::load(file), Catch::Matchers::Contains("--max-spec-size"));
  JsonDocument::set_max_load_bytes(before);
  CHECK(JsonDocument::load(file).root().is_object());
}
