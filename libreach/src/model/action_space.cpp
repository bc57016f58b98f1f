// SPDX-License-Identifier: Apache-2.0
#include "reach/model/action_space.h"

#include <cmath>
#include <set>
#include <sstream>
#include <utility>

#include "reach/core/error.h"

namespace reach {

ActionSpace::ActionSpace(std::vector<std::string> labels, std::vector<std::string> input_names,
                         Eigen::MatrixXd inputs)
    : labels_(std::move(labels)), input_names_(std::move(input_names)), inputs_(std::move(inputs)) {
  REACH_THROW_UNLESS(!labels_.empty(), ModelError, "action space: at least one action is required");
  REACH_THROW_UNLESS(static_cast<Index>(labels_.size()) <= static_cast<Index>(UINT32_MAX),
                     ModelError, "action space: too many actions (" << labels_.size() << ")");
  REACH_THROW_UNLESS(
      inputs_.rows() == static_cast<Eigen::Index>(labels_.size()), ModelError,
      "action space: " << labels_.size() << " labels but " << inputs_.rows() << " input rows");
  REACH_THROW_UNLESS(inputs_.cols() == static_cast<Eigen::Index>(input_names_.size()), ModelError,
                     "action space: " << input_names_.size() << " input names but "
                                      << inputs_.cols() << " input columns");
  std::set<std::string> seen;
  for (const auto& l : labels_)
    REACH_THROW_UNLESS(seen.insert(l).second, ModelError,
                       "action space: action label '" << l << "' is used twice");
  REACH_THROW_UNLESS(inputs_.allFinite(), ModelError, "action space: inputs must be finite");
}

ActionSpace ActionSpace::from_labels(std::vector<std::string> labels) {
  auto n = static_cast<Eigen::Index>(labels.size());
  return ActionSpace(std::move(labels), {}, Eigen::MatrixXd(n, 0));
}

ActionSpace ActionSpace::from_list(std::vector<std::string> labels,
                                   std::vector<std::string> input_names, Eigen::MatrixXd inputs) {
  return ActionSpace(std::move(labels), std::move(input_names), std::move(inputs));
}

ActionSpace ActionSpace::grid(const std::vector<InputAxis>& axes) {
  REACH_THROW_UNLESS(!axes.empty(), ModelError, "action grid: at least one input axis is required");
  Index total = 1;
  std::vector<std::string> names;
  for (const auto& a : axes) {
    REACH_THROW_UNLESS(a.n >= 1, ModelError,
                       "action grid: input '" << a.name << "' needs n >= 1, got " << a.n);
    REACH_THROW_UNLESS(std::isfinite(a.lo) && std::isfinite(a.hi) && a.lo <= a.hi, ModelError,
                       "action grid: input '" << a.name << "' needs lo <= hi, got lo = " << a.lo
                                              << ", hi = " << a.hi);
    REACH_THROW_UNLESS(a.n > 1 || a.lo == a.hi, ModelError,
                       "action grid: input '" << a.name << "' has n = 1 but lo != hi");
    REACH_THROW_UNLESS(total <= 1'000'000 / a.n, ModelError, "action grid: more than 10^6 actions");
    total *= a.n;
    names.push_back(a.name);
  }
  const auto point = [](const InputAxis& a, Index i) {
    return a.n == 1 ? a.lo
                    : a.lo + (a.hi - a.lo) * static_cast<Real>(i) / static_cast<Real>(a.n - 1);
  };
  // Each axis prints with the fewest digits, 6 (the stream's default) or more, that tell its
  // points apart: with 6, 1 and 1.0000005 were both "1", and the labels clashed (issue 30).
  std::vector<std::vector<std::string>> texts(axes.size());
  for (std::size_t j = 0; j < axes.size(); ++j)
    for (int digits = 6; digits <= 17; ++digits) {
      std::set<std::string> distinct;
      texts[j].clear();
      for (Index i = 0; i < axes[j].n; ++i) {
        std::ostringstream text;
        text.precision(digits);
        text << point(axes[j], i);
        distinct.insert(texts[j].emplace_back(text.str()));
      }
      if (static_cast<Index>(distinct.size()) == axes[j].n) break;
    }
  Eigen::MatrixXd inputs(total, static_cast<Eigen::Index>(axes.size()));
  std::vector<std::string> labels;
  labels.reserve(static_cast<std::size_t>(total));
  std::vector<Index> index(axes.size());
  for (Index flat = 0; flat < total; ++flat) {
    Index rest = flat;
    for (std::size_t j = axes.size(); j-- > 0;) {  // last axis fastest
      index[j] = rest % axes[j].n;
      rest /= axes[j].n;
      inputs(flat, static_cast<Eigen::Index>(j)) = point(axes[j], index[j]);
    }
    std::string label;
    for (std::size_t j = 0; j < axes.size(); ++j)
      label += (j ? "," : "") + axes[j].name + "=" + texts[j][static_cast<std::size_t>(index[j])];
    labels.push_back(std::move(label));
  }
  return ActionSpace(std::move(labels), std::move(names), std::move(inputs));
}

std::optional<ActionId> ActionSpace::find(const std::string& label) const {
  for (std::size_t a = 0; a < labels_.size(); ++a)
    if (labels_[a] == label) return static_cast<ActionId>(a);
  return std::nullopt;
}

}  // namespace reach
