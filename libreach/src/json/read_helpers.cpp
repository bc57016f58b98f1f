// SPDX-License-Identifier: Apache-2.0
#include "reach/json/read_helpers.h"

namespace reach {

std::vector<Real> read_vector(const JsonNode& node, Index size, const std::string& what) {
  std::string expected = size >= 0 ? what + " (an array of " + std::to_string(size) + " numbers)"
                                   : what + " (a non-empty array of numbers)";
  if (!node.is_array()) node.fail_expected(expected);
  if (size >= 0 && static_cast<Index>(node.array_size()) != size)
    node.fail("expected " + expected + ", got " + std::to_string(node.array_size()) + " entries");
  if (size < 0 && node.array_size() == 0) node.fail_expected(expected);
  std::vector<Real> v;
  for (std::size_t i = 0; i < node.array_size(); ++i)
    v.push_back(node.at(i).as_real());
  return v;
}

Eigen::MatrixXd read_matrix(const JsonNode& node, Index rows, Index cols, const std::string& what) {
  const std::string expected = what + " (a " + std::to_string(rows) + " x " + std::to_string(cols) +
                               " matrix: an array of " + std::to_string(rows) + " rows of " +
                               std::to_string(cols) + " numbers)";
  if (!node.is_array()) node.fail_expected(expected);
  if (static_cast<Index>(node.array_size()) != rows)
    node.fail("expected " + expected + ", got " + std::to_string(node.array_size()) + " rows");
  Eigen::MatrixXd m(rows, cols);
  for (Index r = 0; r < rows; ++r) {
    JsonNode row = node.at(static_cast<std::size_t>(r));
    if (!row.is_array()) row.fail_expected("a row of " + std::to_string(cols) + " numbers");
    if (static_cast<Index>(row.array_size()) != cols)
      row.fail("expected a row of " + std::to_string(cols) + " numbers of " + what + ", got " +
               std::to_string(row.array_size()));
    for (Index c = 0; c < cols; ++c)
      m(r, c) = row.at(static_cast<std::size_t>(c)).as_real();
  }
  return m;
}

Real read_positive(const JsonNode& node, const std::string& what) {
  const Real v = node.as_real();
  if (!(v > 0)) node.fail_expected(what + " > 0");
  return v;
}

Real read_nonnegative(const JsonNode& node, const std::string& what) {
  const Real v = node.as_real();
  if (!(v >= 0)) node.fail_expected(what + " >= 0");
  return v;
}

}  // namespace reach
