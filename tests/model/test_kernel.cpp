// SPDX-License-Identifier: Apache-2.0
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <vector>

#include "reach/core/error.h"
#include "reach/model/action_space.h"
#include "reach/model/kernel_builder.h"

using namespace reach;
using Catch::Matchers::Contains;

TEST_CASE("KernelBuilder in order produces row-grouped CSR", "[model]") {
  KernelBuilder b(3, 2);
  b.add_row(0, 0);
  b.add_entry(2, 0.25);  // columns given out of order are sorted
  b.add_entry(1, 0.75);
  b.add_row(0, 1);
  b.add_entry(0, 1.0);
  b.add_row(1, 1);  // state 1 has only action 1 enabled
  b.add_entry(1, 0.5);
  b.add_row(2, 0);
  b.add_entry(2, 1.0);
  TransitionKernel k = b.build();
  CHECK(k.num_states() == 3);
  CHECK(k.num_rows() == 4);
  CHECK(k.num_nonzeros() == 5);
  CHECK(std::vector<Index>(k.row_group_start().begin(), k.row_group_start().end()) ==
        std::vector<Index>{0, 2, 3, 4});
  CHECK(k.row_action(2) == 1);
  CHECK(k.columns()[0] == 1);
  CHECK(k.values()[0] == 0.75);
  CHECK(k.find_row(1, 0) == -1);
  CHECK(k.find_row(1, 1) == 2);
  // The row of state 1 loses half its mass (hand count).
  CHECK(k.deficit().rows_with_deficit == 1);
  CHECK(k.deficit().max_row_deficit == Approx(0.5));
  CHECK(k.deficit().worst_row == 2);
  std::vector<Real> v{1.0, 2.0, 4.0};
  CHECK(k.expectation(0, v.data()) == Approx(0.75 * 2 + 0.25 * 4));
}

TEST_CASE("KernelBuilder::add_rows appends runs of rows as add_row and add_entries do", "[model]") {
  // The rows of the test above, in two runs (the second starts mid-state), and one empty run.
  KernelBuilder b(3, 2);
  const std::vector<Index> s1{0}, s2{0, 1, 2}, len1{2}, len2{1, 1, 1};
  const std::vector<ActionId> a1{0}, a2{1, 1, 0};
  const std::vector<StateId> c1{2, 1}, c2{0, 1, 2};
  const std::vector<Real> p1{0.25, 0.75}, p2{1.0, 0.5, 1.0};
  b.add_rows(s1, a1, len1, c1, p1);
  b.add_rows({}, {}, {}, {}, {});
  b.add_rows(s2, a2, len2, c2, p2);
  const TransitionKernel k = b.build();
  CHECK(std::vector<Index>(k.row_group_start().begin(), k.row_group_start().end()) ==
        std::vector<Index>{0, 2, 3, 4});
  CHECK(std::vector<Index>(k.row_start().begin(), k.row_start().end()) ==
        std::vector<Index>{0, 2, 3, 4, 5});
  CHECK(std::vector<StateId>(k.columns().begin(), k.columns().end()) ==
        std::vector<StateId>{1, 2, 0, 1, 2});
  CHECK(std::vector<Real>(k.values().begin(), k.values().end()) ==
        std::vector<Real>{0.75, 0.25, 1.0, 0.5, 1.0});
}

TEST_CASE("KernelBuilder::add_rows reports the first bad row and keeps the rows before",
          "[model][errors]") {
  KernelBuilder b(3, 3);
  for (Index s = 0; s < 3; ++s) {
    b.add_row(s, 0);
    b.add_entry(s, 1.0);
  }
  const std::vector<Index> states{2, 2}, lengths{1, 1};
  const std::vector<ActionId> actions{1, 2};
  const std::vector<Real> p{1.0, 1.0};
  // A successor out of range in the second row, named as add_entries names it.
  CHECK_THROWS_WITH(b.add_rows(states, actions, lengths, std::vector<StateId>{2, 3}, p),
                    Contains("state 2, action 2: successor 3 out of range [0, 3)"));
  // Rows out of order, as add_row reports them.
  CHECK_THROWS_WITH(
      b.add_rows(std::vector<Index>{2, 1}, actions, lengths, std::vector<StateId>{0, 0}, p),
      Contains("row (state 1, action 2) comes after (state 2, action 1)"));
  // Lengths that do not add up to the entries given.
  CHECK_THROWS_WITH(
      b.add_rows(states, actions, std::vector<Index>{1, 2}, std::vector<StateId>{0, 0}, p),
      Contains("rows of 3 entries in all, given 2"));
  // After each error the builder holds only the rows before the calls.
  const TransitionKernel k = b.build();
  CHECK(k.num_rows() == 3);
  CHECK(k.num_nonzeros() == 3);
}

TEST_CASE("A kernel knows when all its rows have the same length", "[model]") {
  // rows of 3 and 1 entries: as many entries as two rows of 2, yet not uniform
  auto kernel = [](std::vector<Index> row_start, Index nnz) {
    std::vector<StateId> col;
    std::vector<Real> val;
    for (Index r = 0; r + 1 < static_cast<Index>(row_start.size()); ++r)
      for (Index e = row_start[static_cast<std::size_t>(r)];
           e < row_start[static_cast<std::size_t>(r) + 1]; ++e) {
        col.push_back(static_cast<StateId>(e - row_start[static_cast<std::size_t>(r)]));
        val.push_back(0.25);
      }
    REQUIRE(static_cast<Index>(val.size()) == nnz);
    const auto rows = static_cast<Index>(row_start.size()) - 1;
    std::vector<Index> group(static_cast<std::size_t>(rows) + 1);
    for (Index r = 0; r <= rows; ++r)
      group[static_cast<std::size_t>(r)] = r;
    return TransitionKernel::from_csr(rows, 1, std::move(group),
                                      std::vector<ActionId>(static_cast<std::size_t>(rows), 0),
                                      std::move(row_start), std::move(col), std::move(val));
  };
  CHECK(kernel({0, 2, 4, 6}, 6).uniform_row_length() == 2);
  CHECK(kernel({0, 3, 4, 6}, 6).uniform_row_length() == 0);
  CHECK(kernel({0, 1, 2, 3}, 3).uniform_row_length() == 1);
  CHECK(kernel({0, 0, 0, 0}, 0).uniform_row_length() == 0);  // empty rows: nothing to unroll
}

TEST_CASE("KernelBuilder from triplets sorts and sums repeats", "[model]") {
  KernelBuilder b(2, 2);
  b.add(1, 0, 0, 0.5);
  b.add(0, 1, 1, 0.2);
  b.add(0, 1, 1, 0.3);  // repeated (state, action, next): summed
  b.add(0, 1, 0, 0.5);
  b.add(1, 0, 1, 0.5);
  TransitionKernel k = b.build();
  CHECK(k.num_rows() == 2);
  CHECK(k.row_action(0) == 1);
  CHECK(k.row_sum(0) == Approx(1.0));
  CHECK(k.values()[1] == Approx(0.5));
  CHECK(k.deficit().rows_with_deficit == 0);
}

TEST_CASE("Kernel validation names state, action and value", "[model][errors]") {
  auto actions = ActionSpace::from_labels({"left", "right"});
  SECTION("row sum above 1") {
    KernelBuilder b(2, actions);
    b.add(0, 1, 0, 0.7);
    b.add(0, 1, 1, 0.4);
    b.add(1, 0, 1, 1.0);
    CHECK_THROWS_WITH(b.build(),
                      Contains("state 0, action 1: row sum 1.1") && Contains("1='right'"));
  }
  SECTION("negative probability") {
    KernelBuilder b(1, 1);
    b.add(0, 0, 0, -0.1);
    CHECK_THROWS_WITH(b.build(), Contains("probability -0.1 is not a finite number >= 0"));
  }
  SECTION("NaN probability") {
    KernelBuilder b(1, 1);
    b.add(0, 0, 0, std::nan(""));
    CHECK_THROWS_WITH(b.build(), Contains("is not a finite number"));
  }
  SECTION("state without any action") {
    KernelBuilder b(3, 1);
    b.add(0, 0, 0, 1);
    b.add(2, 0, 2, 1);
    CHECK_THROWS_WITH(b.build(), Contains("state 1 has no enabled action"));
  }
  SECTION("successor out of range") {
    KernelBuilder b(2, 1);
    CHECK_THROWS_WITH(b.add(0, 0, 2, 0.5), Contains("successor 2 out of range [0, 2)"));
  }
  SECTION("action out of range") {
    KernelBuilder b(2, 2);
    CHECK_THROWS_WITH(b.add(0, 2, 1, 0.5), Contains("action id 2 out of range [0, 2)"));
  }
  SECTION("rows out of order") {
    KernelBuilder b(2, 2);
    b.add_row(1, 0);
    CHECK_THROWS_WITH(b.add_row(0, 0), Contains("rows must be in increasing order"));
  }
  SECTION("successor given twice in one row") {
    KernelBuilder b(2, 1);
    b.add_row(0, 0);
    b.add_entry(1, 0.5);
    b.add_entry(1, 0.5);
    b.add_row(1, 0);
    b.add_entry(1, 1);
    CHECK_THROWS_WITH(b.build(), Contains("successor 1 given twice"));
  }
  SECTION("mixing the two modes") {
    KernelBuilder b(2, 1);
    b.add(0, 0, 1, 1);
    CHECK_THROWS_WITH(b.add_row(0, 0), Contains("cannot be mixed"));
  }
}

TEST_CASE("TransitionKernel::from_csr checks array shapes", "[model][errors]") {
  CHECK_THROWS_WITH(TransitionKernel::from_csr(2, 1, {0, 1}, {0}, {0, 1}, {0}, {1.0}),
                    Contains("row_group_start has 2 entries, expected #states + 1 = 3"));
  CHECK_THROWS_WITH(TransitionKernel::from_csr(1, 1, {0, 1}, {0}, {0, 1}, {0, 0}, {1.0}),
                    Contains("2 columns but 1 values"));
  auto k = TransitionKernel::from_csr(1, 1, {0, 1}, {0}, {0, 1}, {0}, {1.0});
  CHECK(k.memory_bytes() == 2 * 8 + 4 + 2 * 8 + 4 + 8);
}

TEST_CASE("A kernel reads borrowed arrays in place and holds their owner", "[model]") {
  // Two states; state 0: action 0 -> {0: 0.25, 1: 0.75}; state 1: action 0 -> {1: 1}.
  struct Arrays {
    std::vector<Index> groups{0, 1, 2};
    std::vector<ActionId> actions{0, 0};
    std::vector<Index> rows{0, 2, 3};
    std::vector<StateId> columns{0, 1, 1};
    std::vector<Real> values{0.25, 0.75, 1.0};
  };
  auto arrays = std::make_shared<Arrays>();
  std::weak_ptr<Arrays> watch = arrays;
  auto k = std::make_unique<TransitionKernel>(
      TransitionKernel::from_csr_view(2, 1, arrays->groups, arrays->actions, arrays->rows,
                                      arrays->columns, arrays->values, arrays));
  CHECK(k->borrows_arrays());
  CHECK(k->values().data() == arrays->values.data());  // no copy
  arrays.reset();
  REQUIRE_FALSE(watch.expired());  // the kernel keeps its owner alive
  const Real v[] = {0.0, 1.0};
  CHECK(k->expectation(0, v) == 0.75);
  // A copy of a borrowing kernel shares the owner; a copy of an owning kernel reads its own
  // arrays (the copy's views must not point into the original).
  TransitionKernel copy = *k;
  k.reset();
  REQUIRE_FALSE(watch.expired());
  CHECK(copy.expectation(0, v) == 0.75);
  copy = TransitionKernel::from_csr(2, 1, {0, 1, 2}, {0, 0}, {0, 1, 2}, {1, 1}, {0.5, 1.0});
  CHECK(watch.expired());
  CHECK_FALSE(copy.borrows_arrays());
  auto owned = std::make_unique<TransitionKernel>(copy);
  TransitionKernel moved = std::move(copy);
  CHECK(owned->values().data() != moved.values().data());
  CHECK(owned->expectation(0, v) == 0.5);
  CHECK(moved.expectation(0, v) == 0.5);
  owned.reset();
  CHECK(moved.expectation(1, v) == 1.0);
}

TEST_CASE("Borrowed arrays are validated like owned ones", "[model][errors]") {
  std::vector<Index> groups{0, 1, 2}, rows{0, 2, 3};
  std::vector<ActionId> actions{0, 0};
  std::vector<StateId> columns{0, 1, 1};
  std::vector<Real> over{0.5, 0.75, 1.0};  // row 0 sums to 1.25
  CHECK_THROWS_WITH(
      TransitionKernel::from_csr_view(2, 1, groups, actions, rows, columns, over, nullptr),
      Contains("state 0, action 0: row sum 1.25"));
  std::vector<StateId> far{0, 7, 1};
  std::vector<Real> ok{0.25, 0.75, 1.0};
  CHECK_THROWS_WITH(TransitionKernel::from_csr_view(2, 1, groups, actions, rows, far, ok, nullptr),
                    Contains("successor 7 out of range [0, 2)"));
}

TEST_CASE("A row of 16 or more entries is summed in four lanes as documented", "[model]") {
  // One state, rows of 15, 16 and 19 entries, against values of mixed magnitude so that the order
  // of the additions shows in the last bits.
  for (const Index length : {15, 16, 19}) {
    INFO(length << " entries");
    KernelBuilder b(length, 1);
    std::vector<Real> p(static_cast<std::size_t>(length), 1.0 / static_cast<Real>(length));
    std::vector<Real> v(p.size());
    for (std::size_t i = 0; i < v.size(); ++i)
      v[i] = (i % 3 == 0 ? 1e8 : 1) * (1 + 1e-3 * static_cast<Real>(i * i)) * (i % 2 ? -1 : 1);
    for (Index s = 0; s < length; ++s) {
      b.add_row(s, 0);
      if (s == 0)
        for (Index e = 0; e < length; ++e)
          b.add_entry(e, p[static_cast<std::size_t>(e)]);
      else
        b.add_entry(s, 1.0);
    }
    const TransitionKernel k = b.build();
    Real expected = 0;  // the documented order: lanes, (s0 + s1) + (s2 + s3), then the rest
    std::size_t e = 0;
    if (length >= 16) {
      Real lane[4] = {0, 0, 0, 0};
      for (; e + 4 <= p.size(); e += 4)
        for (std::size_t j = 0; j < 4; ++j)
          lane[j] += p[e + j] * v[e + j];
      expected = (lane[0] + lane[1]) + (lane[2] + lane[3]);
    }
    for (; e < p.size(); ++e)
      expected += p[e] * v[e];
    CHECK(k.expectation(0, v.data()) == expected);
    long double exact = 0;  // and within rounding of the exact sum
    for (std::size_t i = 0; i < p.size(); ++i)
      exact += static_cast<long double>(p[i]) * v[i];
    CHECK(std::abs(static_cast<long double>(k.expectation(0, v.data())) - exact) < 1e-7L);
    // A row sum is added the same way: the expectation of 1.
    const std::vector<Real> ones(p.size(), 1.0);
    CHECK(k.row_sum(0) == k.expectation(0, ones.data()));
  }
}

// Few states with long rows (BAS-4D: 3600 states, 8.9e7 entries): validation and the builder's
// row pass cut such kernels into blocks by entries and run them on all threads. The fault they
// report must still be the first in state order.
TEST_CASE("Faults in a kernel of long rows are reported in state order", "[model][errors]") {
  // 4000 states (one block of 4096 states), 4 actions, rows of 100: 1.6e6 entries, 7 blocks.
  const Index n = 4000, m = 4, row = 100;
  auto arrays = [&] {
    struct {
      std::vector<Index> groups, rows;
      std::vector<ActionId> actions;
      std::vector<StateId> columns;
      std::vector<Real> values;
    } a;
    for (Index s = 0; s <= n; ++s)
      a.groups.push_back(s * m);
    for (Index r = 0; r <= n * m; ++r)
      a.rows.push_back(r * row);
    for (Index r = 0; r < n * m; ++r) {
      a.actions.push_back(static_cast<ActionId>(r % m));
      for (Index e = 0; e < row; ++e) {
        a.columns.push_back(static_cast<StateId>(40 * e));
        a.values.push_back(0.5 / static_cast<Real>(row));  // deficit 0.5 in every row
      }
    }
    return a;
  };
  auto from = [&](auto a) {
    return TransitionKernel::from_csr(n, m, std::move(a.groups), std::move(a.actions),
                                      std::move(a.rows), std::move(a.columns), std::move(a.values));
  };
  auto entry = [&](Index state, Index action, Index e) {
    return static_cast<std::size_t>((state * m + action) * row + e);
  };
  SECTION("the first state with a fault is named, not a later one") {
    auto a = arrays();
    a.values[entry(3900, 1, 7)] = 0.9;  // state 3900: row sum above 1
    a.columns[entry(9, 2, 4)] = 80;     // state 9: columns 120, 80 not sorted
    CHECK_THROWS_WITH(from(a), Contains("state 9, action 2: successor 80 repeated or columns not "
                                        "sorted"));
  }
  SECTION("the worst deficit is the first of equals") {
    auto a = arrays();
    a.values[entry(3500, 3, 0)] = 0;  // two rows lose the same mass, in different blocks
    a.values[entry(20, 1, 0)] = 0;
    const TransitionKernel k = from(a);
    CHECK(k.deficit().worst_row == 20 * m + 1);
    CHECK(k.deficit().rows_with_deficit == n * m);
    // validate and row_sum add a row alike, so the record and the row agree to the last bit.
    CHECK(k.deficit().max_row_deficit == 1 - k.row_sum(20 * m + 1));
  }
  SECTION("rows and groups outside the arrays are refused before they are read") {
    auto a = arrays();
    a.rows[1] = n * m * row + 5;  // row 0 would end beyond the entries
    CHECK_THROWS_WITH(from(a), Contains("row 0 spans entries [0, 1600005), outside"));
    auto b = arrays();
    b.groups[1] = n * m + 3;  // state 0 would own rows beyond the last
    CHECK_THROWS_WITH(from(b), Contains("state 0 has rows [0, 16003), outside [0, #rows = 16000)"));
  }
  SECTION("the builder names the first row with a repeated successor") {
    KernelBuilder b(n, m);
    for (Index s = 0; s < n; ++s)
      for (ActionId act = 0; act < m; ++act) {
        b.add_row(s, act);
        for (Index e = row; e-- > 0;)  // descending: the builder sorts every row
          b.add_entry(e == 3 && act == 2 && (s == 3001 || s == 13) ? 160 : 40 * e,
                      0.5 / static_cast<Real>(row));
      }
    CHECK_THROWS_WITH(b.build(), Contains("state 13, action 2: successor 160 given twice"));
  }
}

TEST_CASE("ActionSpace grid enumerates inputs in C order", "[model]") {
  auto a = ActionSpace::grid({{"u1", -1, 1, 3}, {"u2", 0, 1, 2}});
  REQUIRE(a.size() == 6);
  CHECK(a.input_dimension() == 2);
  CHECK(a.input(0)(0) == -1);
  CHECK(a.input(1)(1) == 1);  // last input fastest
  CHECK(a.input(5)(0) == 1);
  CHECK(a.label(1) == "u1=-1,u2=1");
  CHECK(a.find("u1=0,u2=0") == 2);
  CHECK_THROWS_WITH(ActionSpace::from_labels({"a", "a"}), Contains("'a' is used twice"));
  CHECK_THROWS_WITH(ActionSpace::grid({{"u", 0, 1, 1}}), Contains("n = 1 but lo != hi"));
}
