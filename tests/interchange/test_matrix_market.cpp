// SPDX-License-Identifier: Apache-2.0
// Matrix Market kernels: written and read back bit for bit, entries in any order, the errors.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "../support/files.h"
#include "../support/load.h"
#include "reach/core/error.h"
#include "reach/interchange/matrix_market.h"
#include "reach/interchange/prism_export.h"
#include "reach/interchange/property.h"
#include "reach/solve/backward_recursion.h"

namespace fs = std::filesystem;
using namespace reach;
using Catch::Matchers::Contains;

namespace {
const char* kGroups = "%%MatrixMarket matrix array integer general\n3 1\n0\n2\n3\n";
}  // namespace

TEST_CASE("A kernel written as Matrix Market reads back the same, with the same V_0",
          "[interchange][matrix_market]") {
  const auto dir = test::temp_dir("mm");
  auto loaded = test::load_file(test::source_path("examples/explicit/corridor.json"));
  const auto& k = *loaded.built.problem->explicit_kernel();
  write_matrix_market(k, dir / "k.mtx", dir / "k.groups.mtx");
  auto m = read_matrix_market_model(dir / "k.mtx", dir / "k.groups.mtx");
  CHECK(std::equal(k.values().begin(), k.values().end(), m.kernel->values().begin(),
                   m.kernel->values().end()));
  CHECK(std::equal(k.row_group_start().begin(), k.row_group_start().end(),
                   m.kernel->row_group_start().begin(), m.kernel->row_group_start().end()));
  // A spec of type matrix_market with labels from a .lab: corridor's 0.49 and 0.7 (by hand).
  test::write_file(dir / "k.lab", "0=\"init\" 1=\"goal\" 2=\"cliff\"\n0: 2\n1: 0\n2: 0\n3: 1\n");
  nlohmann::json spec = {
      {"model",
       {{"type", "matrix_market"},
        {"matrix", (dir / "k.mtx").string()},
        {"row_groups", (dir / "k.groups.mtx").string()},
        {"labels", (dir / "k.lab").string()}}},
      {"objective",
       {{"type", "reach_avoid"},
        {"optimize", "max"},
        {"horizon", 2},
        {"target", {{"type", "label"}, {"label", "goal"}}},
        {"safe", {{"type", "complement"}, {"of", {{"type", "label"}, {"label", "cliff"}}}}}}}};
  auto r = reach::solve(test::load_json(spec, "mm-spec"));
  CHECK(r.value(0, 1) == Approx(0.49).margin(1e-15));
  CHECK(r.value(0, 2) == Approx(0.7).margin(1e-15));
  fs::remove_all(dir);
}

TEST_CASE("Matrix Market entries may come in any order (scipy writes them by column)",
          "[interchange][matrix_market]") {
  const auto dir = test::temp_dir("mm");
  test::write_file(dir / "g.mtx", kGroups);
  test::write_file(
      dir / "k.mtx",
      "%%MatrixMarket matrix coordinate real general\n% a comment\n3 2 5\n3 2 1\n1 2 0.5\n2 1 "
      "1\n1 1 0.5\n2 2 0\n");
  auto m = read_matrix_market_model(dir / "k.mtx", dir / "g.mtx");
  CHECK(m.kernel->num_states() == 2);
  CHECK(m.kernel->num_rows() == 3);
  CHECK(m.kernel->num_nonzeros() == 4);  // the explicit zero is dropped
  CHECK(m.kernel->row_action(1) == 1);
  fs::remove_all(dir);
}

TEST_CASE("Malformed Matrix Market files are refused with line and column",
          "[interchange][matrix_market][errors]") {
  const auto dir = test::temp_dir("mm");
  test::write_file(dir / "g.mtx", kGroups);
  auto fails = [&](const std::string& kernel, const std::string& expected,
                   const std::string& groups = kGroups) {
    test::write_file(dir / "k.mtx", kernel);
    test::write_file(dir / "g.mtx", groups);
    INFO(kernel);
    CHECK_THROWS_WITH(read_matrix_market_model(dir / "k.mtx", dir / "g.mtx"), Contains(expected));
  };
  const std::string head = "%%MatrixMarket matrix coordinate real general\n";
  fails("%%MatrixMarket matrix coordinate pattern general\n3 2 1\n1 1\n",
        "k.mtx:1:34: expected 'real', got 'pattern'");
  fails(head + "3 2 4\n1 1 0.5\n1 1 0.5\n2 1 1\n3 2 1\n",
        "k.mtx:4: entry (1, 1) is given twice (also at line 3)");
  fails(head + "3 2 3\n1 1 0.5\n2 1 1\n3 2 1\n",
        "k.mtx:3: row 1 (a choice of state 0) sums to 0.5");
  fails(head + "3 2 3\n1 3 1\n2 1 1\n3 2 1\n", "k.mtx:3:3: column 3 is outside 1..2");
  fails(head + "3 2 4\n1 1 1\n2 1 1\n3 2 1\n",
        "k.mtx:5: the size line declares 4 entries, the file has 3");
  fails(head + "4 2 3\n1 1 1\n2 1 1\n3 2 1\n", "k.mtx:2:1: the matrix has 4 rows, the row groups");
  fails(head + "3 2 3\n1 1 1\n2 1 1\n3 2 1\n", "g.mtx:5:1: row-group starts must increase",
        "%%MatrixMarket matrix array integer general\n3 1\n0\n2\n2\n");
  fails(head + "3 2 3\n1 1 -1\n2 1 1\n3 2 1\n",
        "k.mtx:3:5: expected a probability in [0, 1], got -1");
  fs::remove_all(dir);
}

TEST_CASE("A problem exported as Matrix Market reads back with its labels and property",
          "[interchange][matrix_market][export]") {
  // Rows that lose mass (a grid's edge) go to a sink, so the files pass the sum check.
  // a: to b 0.3, stay 0.2, lose 0.5; b is the target. Reach, N = 2, by hand:
  // V_1(a) = 0.3, V_0(a) = 0.3 + 0.2 * 0.3 = 0.36. Safety with S = {a: 0.9, b: 1} and a
  // staying with 0.5, losing 0.5 (random S: the absorbing encoding): 0.9 * 0.5 * 0.9 * 0.5 *
  // 0.9 = 0.18225.
  const char* reach_spec = R"({
    "model": {"type": "explicit", "states": ["a", "b"], "actions": ["go"],
              "transitions": [{"from": "a", "action": "go", "to": {"b": 0.3, "a": 0.2}},
                              {"from": "b", "action": "go", "to": {"b": 1}}]},
    "objective": {"type": "reach", "optimize": "max", "horizon": 2,
                  "target": {"type": "states", "states": ["b"]}},
    "report": {"initial_states": ["a"]}})";
  const char* safety_spec = R"({
    "model": {"type": "explicit", "states": ["a", "b"], "actions": ["go"],
              "transitions": [{"from": "a", "action": "go", "to": {"a": 0.5}},
                              {"from": "b", "action": "go", "to": {"b": 1}}]},
    "objective": {"type": "safety", "optimize": "max", "horizon": 2,
                  "safe": {"type": "covering", "values": {"a": 0.9, "b": 1}}},
    "report": {"initial_states": ["a"]}})";
  const auto dir = test::temp_dir("mm-export");
  for (auto [text, expected] : {std::pair{reach_spec, 0.36}, std::pair{safety_spec, 0.18225}}) {
    auto loaded = test::load_json(nlohmann::json::parse(text), "leaky");
    REQUIRE(reach::solve(loaded).value(0, 0) == Approx(expected).margin(1e-15));
    std::vector<fs::path> written;
    const auto e = export_matrix_market(*loaded.built.problem, {"go"}, {0}, dir / "m",
                                        PrismEncoding::Auto, &written);
    CHECK(written.size() == 4);
    CHECK(test::read_text(dir / "m.props") == e.property + "\n");
    auto m = read_matrix_market_model(dir / "m.mtx", dir / "m.groups.mtx", dir / "m.lab");
    CHECK(m.initial_states == std::vector<StateId>{0});
    nlohmann::json spec = {{"model",
                            {{"type", "matrix_market"},
                             {"matrix", (dir / "m.mtx").string()},
                             {"row_groups", (dir / "m.groups.mtx").string()},
                             {"labels", (dir / "m.lab").string()}}},
                           {"objective", objective_node(parse_property(e.property))}};
    CHECK(reach::solve(test::load_json(spec, "mm-back")).value(0, 0) ==
          Approx(expected).margin(1e-15));
  }
  fs::remove_all(dir);
}

TEST_CASE("Matrix Market rows are normalised before the sum check as PRISM files are",
          "[interchange][matrix_market]") {
  const auto dir = test::temp_dir("mm-normalize");
  test::write_file(dir / "g.mtx", "%%MatrixMarket matrix array integer general\n3 1\n0\n1\n2\n");
  // Row 1 sums to 0.9 (outside any tolerance unless normalised: then 0.5 + 0.5); row 2 to
  // 1.000002 (within PRISM's 1e-5: divided by its sum, so 1/2 each, by hand).
  test::write_file(dir / "k.mtx",
                   "%%MatrixMarket matrix coordinate real general\n2 2 4\n1 1 0.45\n1 2 0.45\n"
                   "2 1 0.500001\n2 2 0.500001\n");
  CHECK_THROWS_WITH(read_matrix_market_model(dir / "k.mtx", dir / "g.mtx"),
                    Contains("sums to 0.9, expected 1"));
  ExplicitImportOptions o;
  o.normalize = true;
  auto m = read_matrix_market_model(dir / "k.mtx", dir / "g.mtx", {}, o);
  CHECK(m.kernel->values()[0] == Approx(0.5).margin(1e-15));
  CHECK(m.kernel->row_sum(1) == Approx(1).margin(1e-15));
  CHECK(m.kernel->values()[2] == Approx(0.5).margin(1e-15));
  fs::remove_all(dir);
}
