// MatricesNear: gtest predicate comparing two Eigen objects entry by entry with an absolute
// tolerance. The failure message names the first bad entry; a NaN anywhere is a mismatch (a NaN
// is never "near" anything), equal infinities match.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <sstream>

namespace quadtune::testing {

template <typename A, typename B>
::testing::AssertionResult MatricesNear(const Eigen::MatrixBase<A>& a,
                                        const Eigen::MatrixBase<B>& b,
                                        double abs_tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "size mismatch: " << a.rows() << "x" << a.cols()
                                         << " vs " << b.rows() << "x" << b.cols();
  }
  for (Eigen::Index j = 0; j < a.cols(); ++j) {
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      const double x = static_cast<double>(a(i, j));
      const double y = static_cast<double>(b(i, j));
      const bool same_infinity = std::isinf(x) && std::isinf(y) && x == y;
      const double diff = std::abs(x - y);
      if (std::isnan(x) || std::isnan(y) || (!same_infinity && !(diff <= abs_tol))) {
        std::ostringstream msg;
        msg.precision(17);
        msg << "entry (" << i << ", " << j << "): " << x << " vs " << y << ", |difference| " << diff
            << " > tolerance " << abs_tol;
        if (std::isnan(x) || std::isnan(y)) msg << " (NaN)";
        const Eigen::IOFormat fmt(Eigen::FullPrecision, 0, ", ", "; ", "", "", "[", "]");
        msg << "\n  a = " << a.format(fmt) << "\n  b = " << b.format(fmt);
        return ::testing::AssertionFailure() << msg.str();
      }
    }
  }
  return ::testing::AssertionSuccess();
}

}  // namespace quadtune::testing
