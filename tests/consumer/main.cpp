// SPDX-License-Identifier: Apache-2.0
// Builds a two-state reach problem with the installed headers and checks the hand value:
// from state 0, reach state 1 with probability 1/2 per step: 1 - (1/2)^3 = 0.875 in N = 3 steps.
#include <cmath>
#include <cstdio>
#include <memory>

#include <reach/model/kernel_builder.h>
#include <reach/solve/backward_recursion.h>

int main() {
  reach::KernelBuilder b(2, 1);
  b.add(0, 0, 0, 0.5);
  b.add(0, 0, 1, 0.5);
  b.add(1, 0, 1, 1.0);
  auto kernel = std::make_shared<const reach::TransitionKernel>(b.build());
  std::vector<reach::Index> goal{1};
  auto problem = reach::ReachAvoidProblem::reach(
      kernel, reach::CoveringSequence::constant(reach::CoveringFunction::indicator_of(2, goal)), 3,
      reach::Direction::Sup);
  double v = reach::solve(problem).value(0, 0);
  std::printf("consumer: V_0(0) = %.6f (expected 0.875)\n", v);
  return std::abs(v - 0.875) < 1e-12 ? 0 : 1;
}
