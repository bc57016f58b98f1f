// SPDX-License-Identifier: Apache-2.0
// Internal to the built-in model types: reading a "grid" model node into a GridModel (the
// reader has checked its keys against the type's parameters; this checks what a table cannot:
// names, clashes, modes, the noise of periodic axes, switching probabilities).
#pragma once

#include "reach/model/grid_model.h"
#include "reach/plugin/build_context.h"

namespace reach::detail {

GridModel parse_grid_model(const JsonNode& node, BuildContext& ctx);

}  // namespace reach::detail
