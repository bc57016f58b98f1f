// SPDX-License-Identifier: Apache-2.0
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "../support/load.h"
#include "reach/core/error.h"
#include "reach/output/atomic_directory.h"
#include "reach/output/npy.h"
#include "reach/output/result_writer.h"
#include "reach/solve/backward_recursion.h"

namespace fs = std::filesystem;
using namespace reach;
using Catch::Matchers::Contains;

namespace {
fs::path scratch(const std::string& name) {
  fs::path p =
      fs::temp_directory_path() / ("reach-test-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}
}  // namespace

TEST_CASE(".npy files round-trip and carry a 64-byte aligned header", "[io][npy]") {
  fs::path dir = scratch("npy");
  fs::create_directories(dir);
  std::vector<double> v{0.5, 1.0, 0.25, 0.0, 1e-300, 1.0};
  write_npy(dir / "a.npy", v, {2, 3});
  auto a = read_npy_double(dir / "a.npy");
  CHECK(a.shape == std::vector<Index>{2, 3});
  CHECK(a.data == v);
  // Header + data: the data starts at a multiple of 64 bytes (format spec, version 1.0).
  CHECK((fs::file_size(dir / "a.npy") - v.size() * 8) % 64 == 0);
  std::vector<double> one{3.0};
  write_npy(dir / "b.npy", one, {1});
  CHECK(read_npy_double(dir / "b.npy").shape == std::vector<Index>{1});
  CHECK_THROWS_WITH(write_npy(dir / "c.npy", one, {2}), Contains("shape holds 2 elements"));
  fs::remove_all(dir);
}

TEST_CASE("AtomicDirectory leaves nothing behind unless committed", "[io][atomic]") {
  fs::path dest = scratch("atomic");
  {
    AtomicDirectory out(dest);
    std::ofstream(out.file("summary.json")) << "{}";
  }  // not committed: as if the run had failed
  CHECK_FALSE(fs::exists(dest));
  for (const auto& e : fs::directory_iterator(dest.parent_path()))
    CHECK(e.path().filename().string().find(dest.filename().string() + ".partial") ==
          std::string::npos);
  {
    AtomicDirectory out(dest);
    std::ofstream(out.file("summary.json")) << "{\"run\": 1}";
    out.commit();
  }
  CHECK(fs::exists(dest / "summary.json"));
  {
    AtomicDirectory out(dest);  // replacing an earlier result is allowed
    std::ofstream(out.file("summary.json")) << "{\"run\": 2}";
    out.commit();
  }
  std::ifstream in(dest / "summary.json");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(text == "{\"run\": 2}");
  fs::remove_all(dest);
  // A folder that is not a result directory is never replaced.
  fs::create_directories(dest);
  std::ofstream(dest / "thesis.tex") << "precious";
  CHECK_THROWS_WITH(AtomicDirectory(dest), Contains("refusing to replace"));
  CHECK(fs::exists(dest / "thesis.tex"));
  fs::remove_all(dest);
}

TEST_CASE("write_result writes summary, values and policy with documented shapes", "[io]") {
  auto spec = test::load_file(fs::path(REACH_SOURCE_DIR) / "examples/explicit/gamble.json");
  auto r = solve(spec);
  fs::path dest = scratch("result");
  write_result(dest, spec, r, test::registry());
  auto values = read_npy_double(dest / "values.npy");
  CHECK(values.shape == std::vector<Index>{3, 3});  // (N + 1, #states)
  CHECK(values.data[0] == Approx(0.95));            // V_0(start)
  CHECK(fs::exists(dest / "policy.npy"));
  std::ifstream in(dest / "summary.json");
  auto summary = nlohmann::json::parse(in);
  CHECK(summary["initial_states"][0]["state"] == "start");
  CHECK(summary["initial_states"][0]["V0"].get<double>() == Approx(0.95));
  CHECK(summary["initial_states"][0]["action0"] == "safe");
  CHECK(summary["files"]["policy"]["shape"] == nlohmann::json::array({2, 3}));
  CHECK(summary["model"]["nonzeros"] == 6);
  fs::remove_all(dest);
}
