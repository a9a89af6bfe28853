// Optimiser test functions shared by the PSO tests.
#pragma once

#include <Eigen/Core>

namespace pingpong::planner::testing {

// The 4-D Rosenbrock function: minimum 0 at (1, 1, 1, 1), a local minimum near 3.70.
inline double rosenbrock(const Eigen::Vector4d& x) {
  double sum = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double a = x[i + 1] - x[i] * x[i];
    const double b = 1.0 - x[i];
    sum += 100.0 * a * a + b * b;
  }
  return sum;
}

}  // namespace pingpong::planner::testing
