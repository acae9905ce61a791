// Tests of the test helper test_utils/dual.h: the control identities rely on it being exact.
#include "test_utils/dual.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test_utils/tolerances.h"

namespace quadtune::testing {
namespace {

TEST(DualTest, ArithmeticFollowsTheRulesOfDifferentiation) {
  const Dual x(2.0, 1.0), y(3.0, -0.5);
  EXPECT_DOUBLE_EQ((x + y).d, 0.5);
  EXPECT_DOUBLE_EQ((x - y).d, 1.5);
  EXPECT_DOUBLE_EQ((x * y).d, 1.0 * 3.0 + 2.0 * -0.5);
  EXPECT_DOUBLE_EQ((x / y).d, (1.0 * 3.0 - 2.0 * -0.5) / 9.0);
  EXPECT_DOUBLE_EQ((2.0 / y).d, -2.0 * -0.5 / 9.0);
  EXPECT_DOUBLE_EQ((5.0 - x).d, -1.0);
  EXPECT_DOUBLE_EQ((x * 4.0).d, 4.0);
  EXPECT_DOUBLE_EQ((-x).v, -2.0);
  Dual z = x;
  z *= y;
  EXPECT_DOUBLE_EQ(z.d, (x * y).d);
  z /= y;
  EXPECT_DOUBLE_EQ(z.v, 2.0);
  EXPECT_NEAR(z.d, 1.0, kRoundoffTol);
}

TEST(DualTest, ElementaryFunctionsHaveTheirDerivatives) {
  const double a = 0.7;
  const Dual x(a, 1.0);
  EXPECT_DOUBLE_EQ(sin(x).d, std::cos(a));
  EXPECT_DOUBLE_EQ(cos(x).d, -std::sin(a));
  EXPECT_DOUBLE_EQ(tan(x).d, 1.0 / (std::cos(a) * std::cos(a)));
  EXPECT_DOUBLE_EQ(sqrt(x).d, 0.5 / std::sqrt(a));
  EXPECT_DOUBLE_EQ(atan(x).d, 1.0 / (1.0 + a * a));
  EXPECT_DOUBLE_EQ(abs(Dual(-a, 1.0)).d, -1.0);
}

TEST(DualTest, CompositionAgreesWithCentralDifferences) {
  // f(t) = sqrt(1 + tan(t)^2) * sin(3 t) / (2 + cos(t)); central difference with h = 1e-5 has
  // truncation h^2/6 |f'''| <= 1e-10 * 100 here and rounding 1e-16 / h = 1e-11.
  auto f = [](auto t) {
    using std::cos;
    using std::sin;
    using std::sqrt;
    using std::tan;
    return sqrt(1.0 + tan(t) * tan(t)) * sin(3.0 * t) / (2.0 + cos(t));
  };
  const double h = 1e-5;
  for (double t = -1.2; t <= 1.2; t += 0.1) {
    const double fd = (f(t + h) - f(t - h)) / (2 * h);
    EXPECT_NEAR(f(Dual(t, 1.0)).d, fd, 1e-8) << t;
    EXPECT_DOUBLE_EQ(f(Dual(t, 1.0)).v, f(t));
  }
}

TEST(DualTest, ComparisonsUseTheValueOnly) {
  EXPECT_TRUE(Dual(1.0, 5.0) == Dual(1.0, -3.0));
  EXPECT_TRUE(Dual(1.0, 5.0) < Dual(2.0, -3.0));
  EXPECT_FALSE(Dual(0.0, 1.0) != Dual(0.0));
}

}  // namespace
}  // namespace quadtune::testing
