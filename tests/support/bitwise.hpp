// Bit-for-bit comparisons of doubles and fixed-size Eigen vectors, for determinism tests.
#pragma once

#include <bit>
#include <cstdint>

#include <Eigen/Core>

namespace pingpong::testing {

inline std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

template <int N>
bool bitwise_equal(const Eigen::Matrix<double, N, 1>& a, const Eigen::Matrix<double, N, 1>& b) {
  for (int d = 0; d < N; ++d) {
    if (bits(a[d]) != bits(b[d])) return false;
  }
  return true;
}

}  // namespace pingpong::testing
