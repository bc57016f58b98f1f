// SPDX-License-Identifier: Apache-2.0
// Replays the fuzzer's findings (tests/fuzz/regressions/, see docs/reliability.md): each input
// must end as the spec path's own error (a reach::Error, which the CLI maps to an exit code) or
// load, never as another exception. When NAME.expected exists, the error must contain its line.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "../support/load.h"

namespace fs = std::filesystem;
using namespace reach;

TEST_CASE("Fuzzer findings stay fixed", "[io][fuzz][errors]") {
  Index inputs = 0, skipped = 0;
  for (const auto& entry : fs::directory_iterator(test::source_path("tests/fuzz/regressions"))) {
    if (entry.path().extension() == ".expected") continue;
    ++inputs;
    const std::string text = test::read_text(entry.path());
    if (const std::string missing = test::missing_plugin(text); !missing.empty()) {
      WARN(entry.path().filename().string()
           << ": skipped, plugin '" << missing << "' was not built");
      ++skipped;
      continue;
    }
    fs::path expected_file = entry.path();
    expected_file.replace_extension(".expected");
    std::string expected;
    if (fs::exists(expected_file)) std::getline(std::ifstream(expected_file) >> std::ws, expected);
    INFO(entry.path().filename().string());
    BuildOptions options;
    options.memory_limit_bytes = 8.0 * 1024 * 1024;  // as the fuzz target
    try {
      (void)load_problem(JsonDocument::parse(text, entry.path().string()), test::registry(),
                         &test::loader(), options);
      CHECK(expected.empty());
    } catch (const reach::Error& e) {
      if (!expected.empty()) CHECK_THAT(e.what(), Catch::Matchers::Contains(expected));
    } catch (const std::exception& e) {
      FAIL("escaped as another exception: " << e.what());
    }
  }
  CHECK(inputs - skipped > 0);
}
