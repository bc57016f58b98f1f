// SPDX-License-Identifier: Apache-2.0
// Reading numbers, vectors and matrices from spec nodes, with errors that name the JSON pointer
// and what was expected. For the built-in types and for plugin authors alike.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "reach/json/json_node.h"

namespace reach {

/// A vector of `size` finite numbers (size < 0: any non-empty length).
std::vector<Real> read_vector(const JsonNode& node, Index size, const std::string& what);
/// A rows x cols matrix written as an array of rows.
Eigen::MatrixXd read_matrix(const JsonNode& node, Index rows, Index cols, const std::string& what);
/// A finite number > 0; `what` names it ("a radius").
Real read_positive(const JsonNode& node, const std::string& what);
/// A finite number >= 0.
Real read_nonnegative(const JsonNode& node, const std::string& what);

}  // namespace reach
