// SPDX-License-Identifier: Apache-2.0
// Matrix Market kernels: written and read back bit for bit, entries in any order, the errors.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "../support/files.h"
#include "../support/load.h"
#include "reach/core/error.h"
#include "reach/interchange/matrix_market.h"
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
