// Eigen comparisons for gtest that print both operands and their difference on failure
// (after Drake's CompareMatrices). Use as EXPECT_TRUE(CompareMatrices(a, b, 1e-9)).
#pragma once

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include <Eigen/Core>
#include <gtest/gtest.h>

namespace pingpong::testing {

enum class MatrixCompareType { kAbsolute, kRelative };

// Passes when |a_ij − b_ij| ≤ tolerance for every entry (kAbsolute), or
// ≤ tolerance·max(1, |a_ij|, |b_ij|) (kRelative). NaN anywhere fails.
template <typename DerivedA, typename DerivedB>
::testing::AssertionResult CompareMatrices(const Eigen::MatrixBase<DerivedA>& a,
                                           const Eigen::MatrixBase<DerivedB>& b,
                                           double tolerance,
                                           MatrixCompareType type = MatrixCompareType::kAbsolute) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "size mismatch: " << a.rows() << "x" << a.cols()
                                         << " vs " << b.rows() << "x" << b.cols();
  }
  double worst = 0.0;
  Eigen::Index wi = 0, wj = 0;
  bool ok = true;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      const double x = static_cast<double>(a(i, j));
      const double y = static_cast<double>(b(i, j));
      const double diff = std::abs(x - y);
      double allowed = tolerance;
      if (type == MatrixCompareType::kRelative) {
        allowed *= std::max({1.0, std::abs(x), std::abs(y)});
      }
      if (!(diff <= allowed)) ok = false;  // also catches NaN
      if (!(diff <= worst)) {
        worst = diff;
        wi = i;
        wj = j;
      }
    }
  }
  if (ok) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os.precision(17);
  const Eigen::IOFormat fmt(Eigen::FullPrecision, 0, ", ", "; ", "", "", "[", "]");
  os << "matrices differ by more than " << tolerance
     << (type == MatrixCompareType::kRelative ? " (relative)" : "") << "\n  a      = "
     << a.format(fmt) << "\n  b      = " << b.format(fmt)
     << "\n  a − b  = " << (a - b).format(fmt) << "\n  largest |a − b| = " << worst << " at ("
     << wi << ", " << wj << ")";
  return ::testing::AssertionFailure() << os.str();
}

}  // namespace pingpong::testing
