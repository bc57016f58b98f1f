// SPDX-License-Identifier: Apache-2.0
// What an imported model ("prism", "matrix_market") read, for the export to write it back.
#pragma once

#include <string>
#include <vector>

#include "reach/interchange/labelled_model.h"
#include "reach/plugin/model_definition.h"

namespace reach {

/// The labelled model an imported model type read, or null for any other model.
const LabelledModel* imported_labelled_model(const ModelDefinition& model);

/// Each kernel row's own action name as the file gave it ("" where unnamed), or empty if the
/// model is not imported or its file names no action. A choice index may carry different
/// names in different states (a and loop as choice 0), which the action labels cannot say.
std::vector<std::string> imported_row_action_names(const ModelDefinition& model);

}  // namespace reach
