// SPDX-License-Identifier: Apache-2.0
// A finite set of labelled actions, each with an input vector u in R^m.
//
// Built from an explicit list or as a grid over a box of inputs (per input axis: n points from
// lo to hi inclusive, C order with the last input fastest). Which actions are enabled in which
// state is not stored here: it is the set of rows a state owns in its TransitionKernel.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "reach/core/types.h"

namespace reach {

/// One input axis of an action grid: n >= 1 values evenly spaced from lo to hi inclusive
/// (n = 1 requires lo == hi).
struct InputAxis {
  std::string name;
  Real lo = 0;
  Real hi = 0;
  Index n = 1;
};

class ActionSpace {
 public:
  /// Actions with labels only (input dimension 0).
  static ActionSpace from_labels(std::vector<std::string> labels);
  /// Actions with labels and inputs: inputs.rows() == labels.size(), columns named input_names.
  static ActionSpace from_list(std::vector<std::string> labels,
                               std::vector<std::string> input_names, Eigen::MatrixXd inputs);
  /// The grid of all input combinations; labels read "u1=-0.1,u2=0".
  static ActionSpace grid(const std::vector<InputAxis>& axes);

  Index size() const { return static_cast<Index>(labels_.size()); }
  Index input_dimension() const { return inputs_.cols(); }
  const std::string& label(ActionId a) const { return labels_[a]; }
  const std::vector<std::string>& labels() const { return labels_; }
  const std::vector<std::string>& input_names() const { return input_names_; }
  /// Input vector of action a (row a of the #actions x m matrix).
  Eigen::VectorXd input(ActionId a) const { return inputs_.row(a).transpose(); }
  const Eigen::MatrixXd& inputs() const { return inputs_; }
  std::optional<ActionId> find(const std::string& label) const;

 private:
  ActionSpace(std::vector<std::string> labels, std::vector<std::string> input_names,
              Eigen::MatrixXd inputs);

  std::vector<std::string> labels_;
  std::vector<std::string> input_names_;
  Eigen::MatrixXd inputs_;
};

}  // namespace reach
