// SPDX-License-Identifier: Apache-2.0
#include "reach/plugin/model_definition.h"

namespace reach {

namespace {
std::optional<Index> position(const std::vector<std::string>& names, std::string_view name) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<Index>(i);
  return std::nullopt;
}
}  // namespace

std::optional<Index> SetSpace::axis(std::string_view name) const {
  return position(axis_names, name);
}
std::optional<Index> SetSpace::mode(std::string_view name) const {
  return position(mode_names, name);
}
std::optional<Index> SetSpace::state(std::string_view name) const {
  return position(state_names, name);
}

}  // namespace reach
