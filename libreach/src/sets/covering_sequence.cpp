// SPDX-License-Identifier: Apache-2.0
#include "reach/sets/covering_sequence.h"

#include <utility>

#include "reach/core/error.h"

namespace reach {

CoveringSequence CoveringSequence::constant(CoveringFunction f) {
  CoveringSequence s;
  s.functions_.push_back(std::make_shared<const CoveringFunction>(std::move(f)));
  return s;
}

CoveringSequence CoveringSequence::time_indexed(std::vector<CoveringFunction> per_step) {
  REACH_THROW_UNLESS(!per_step.empty(), ModelError,
                     "covering sequence: a time-indexed sequence needs at least one step");
  std::vector<std::shared_ptr<const CoveringFunction>> functions;
  std::vector<Index> steps;
  for (auto& f : per_step) {
    steps.push_back(static_cast<Index>(functions.size()));
    functions.push_back(std::make_shared<const CoveringFunction>(std::move(f)));
  }
  return shared(std::move(functions), std::move(steps));
}

CoveringSequence CoveringSequence::shared(
    std::vector<std::shared_ptr<const CoveringFunction>> functions,
    std::vector<Index> step_to_function) {
  REACH_THROW_UNLESS(!functions.empty() && !step_to_function.empty(), ModelError,
                     "covering sequence: needs at least one function and one step");
  for (const auto& f : functions) {
    REACH_THROW_UNLESS(f != nullptr, ModelError, "covering sequence: null function");
    REACH_THROW_UNLESS(f->size() == functions.front()->size(), ModelError,
                       "covering sequence: functions over " << functions.front()->size() << " and "
                                                            << f->size()
                                                            << " states cannot be mixed");
  }
  for (std::size_t k = 0; k < step_to_function.size(); ++k)
    REACH_THROW_UNLESS(
        step_to_function[k] >= 0 && step_to_function[k] < static_cast<Index>(functions.size()),
        ModelError,
        "covering sequence: step " << k << " uses function " << step_to_function[k] << ", only "
                                   << functions.size() << " given");
  CoveringSequence s;
  s.functions_ = std::move(functions);
  s.step_to_function_ = std::move(step_to_function);
  return s;
}

CoveringSequence CoveringSequence::complement() const {
  CoveringSequence s;
  for (const auto& f : functions_)
    s.functions_.push_back(std::make_shared<const CoveringFunction>(f->complement()));
  s.step_to_function_ = step_to_function_;
  return s;
}

}  // namespace reach
