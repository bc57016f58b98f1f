// SPDX-License-Identifier: Apache-2.0
// Internal to expr/: what an Expression holds (expression.cpp evaluates it at points,
// expression_bounds.cpp over boxes).
#pragma once

#include <muParser.h>

#include <map>
#include <memory>
#include <string>

#include "reach/expr/expression.h"

namespace reach {

struct Expression::Impl {
  mu::Parser parser;
  std::unique_ptr<double[]> slots;  // stable addresses bound with DefineVar
  // Callback address -> function name, filled by the first bounds() call.
  std::map<void*, std::string> function_names;
};

}  // namespace reach
