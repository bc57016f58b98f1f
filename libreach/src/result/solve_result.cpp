// SPDX-License-Identifier: Apache-2.0
#include "reach/result/solve_result.h"

namespace reach {

std::string to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::Solved:
      return "solved";
    case SolveStatus::Cancelled:
      return "cancelled";
  }
  return "unknown";
}

}  // namespace reach
