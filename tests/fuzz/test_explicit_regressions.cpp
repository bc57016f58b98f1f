// SPDX-License-Identifier: Apache-2.0
// Replays the model-file fuzz target's findings (tests/fuzz/explicit_regressions/, format in
// its README.md) through the target's readers: the PRISM/Storm explicit reader, the Matrix
// Market reader and the property reader. Each must end in a reach::Error or succeed, never
// crash or throw another exception; NAME.expected is one line one of the errors must contain.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string_view>
#include <vector>

#include "../support/files.h"
#include "../support/load.h"
#include "reach/core/error.h"
#include "reach/interchange/matrix_market.h"
#include "reach/interchange/prism_explicit.h"
#include "reach/interchange/property.h"

namespace fs = std::filesystem;
using namespace reach;

namespace {

// As tests/fuzz/fuzz_explicit.cpp splits its input: up to three parts at lines "---".
std::vector<std::string> split_parts(std::string_view input) {
  std::vector<std::string> parts;
  for (;;) {
    const auto at = input.find("\n---\n");
    if (at == std::string_view::npos || parts.size() == 2) {
      parts.emplace_back(input);
      return parts;
    }
    parts.emplace_back(input.substr(0, at + 1));
    input.remove_prefix(at + 5);
  }
}

// Runs `f`; returns the reach::Error's message ("" when it succeeds).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const reach::Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    FAIL("escaped as another exception: " << e.what());
  }
  return {};
}

}  // namespace

TEST_CASE("Model-file fuzzer findings stay fixed", "[interchange][fuzz][errors]") {
  const auto dir = test::temp_dir("explicit-regressions");
  Index inputs = 0;
  for (const auto& entry :
       fs::directory_iterator(test::source_path("tests/fuzz/explicit_regressions"))) {
    const auto name = entry.path().filename().string();
    if (entry.path().extension() == ".expected" || name == "README.md") continue;
    ++inputs;
    INFO(name);
    const auto parts = split_parts(test::read_text(entry.path()));
    const char* names[] = {"m.tra", "m.lab", "m.sta"};
    std::vector<fs::path> files;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      files.push_back(dir / names[i]);
      test::write_file(files.back(), parts[i]);
    }
    std::vector<std::string> errors;
    errors.push_back(error_of([&] {
      ExplicitImportOptions o;
      o.threads = 2;
      o.chunk_bytes = 1;
      (void)read_explicit_model({files[0], files.size() > 1 ? files[1] : fs::path(),
                                 files.size() > 2 ? files[2] : fs::path()},
                                o);
    }));
    if (files.size() > 1)
      errors.push_back(error_of([&] { (void)read_matrix_market_model(files[0], files[1]); }));
    errors.push_back(error_of([&] {
      const auto nl = parts[0].find('\n');
      (void)parse_property(std::string_view(parts[0]).substr(0, nl));
    }));
    fs::path expected_file = entry.path();
    expected_file.replace_extension(".expected");
    if (!fs::exists(expected_file)) continue;
    std::string expected;
    std::getline(std::ifstream(expected_file) >> std::ws, expected);
    bool found = false;
    for (const auto& e : errors)
      found = found || e.find(expected) != std::string::npos;
    CHECK(found);
    if (!found)
      for (const auto& e : errors)
        WARN("error: " << e);
  }
  CHECK(inputs > 0);
  fs::remove_all(dir);
}
