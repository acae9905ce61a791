#include "common/trig.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include "common/random.h"

namespace quadtune {
namespace {

// The claim of common/trig.h is "within 1 ulp of the true value". The truth here is the x87
// long double sinl / cosl (64-bit significand: its own error is ~2^-11 of a double ulp, so it
// cannot hide an error of 1 ulp). The error is measured in ulps of the double result.
constexpr double kMaxUlps = 1.0;

double UlpOf(double v) {
  const double a = std::abs(v);
  return std::nextafter(a, std::numeric_limits<double>::infinity()) - a;
}

double SinErrorUlps(double x, double got) {
  const long double truth = std::sin(static_cast<long double>(x));
  return static_cast<double>(std::abs(static_cast<long double>(got) - truth)) /
         UlpOf(static_cast<double>(truth));
}
double CosErrorUlps(double x, double got) {
  const long double truth = std::cos(static_cast<long double>(x));
  return static_cast<double>(std::abs(static_cast<long double>(got) - truth)) /
         UlpOf(static_cast<double>(truth));
}

/// Worst errors over `count` uniform arguments in [-half_width, half_width].
void CheckRange(double half_width, int count, std::uint64_t seed) {
  double worst_sin = 0.0, worst_cos = 0.0, at_sin = 0.0, at_cos = 0.0;
  for (int i = 0; i < count; ++i) {
    const double x = half_width * (2.0 * UniformOpen(Mix64(SplitSeed(seed, i))) - 1.0);
    const SinCosValue v = SinCos(x);
    const double es = SinErrorUlps(x, v.s), ec = CosErrorUlps(x, v.c);
    if (es > worst_sin) worst_sin = es, at_sin = x;
    if (ec > worst_cos) worst_cos = ec, at_cos = x;
  }
  EXPECT_LE(worst_sin, kMaxUlps) << "sin, |x| <= " << half_width << ", at x = " << at_sin;
  EXPECT_LE(worst_cos, kMaxUlps) << "cos, |x| <= " << half_width << ", at x = " << at_cos;
}

TEST(TrigTest, WithinOneUlpInsideTheKernelInterval) {
  CheckRange(std::numbers::pi / 4, 1'000'000, 1);
}
TEST(TrigTest, WithinOneUlpForEulerAngles) { CheckRange(4.0, 1'000'000, 2); }
// omega t of the scenarios: up to 8 pi rad/s over 10^3 s, and the edge of the reduction.
TEST(TrigTest, WithinOneUlpForSinusoidArguments) { CheckRange(3.0e4, 1'000'000, 3); }
TEST(TrigTest, WithinOneUlpUpToTheReductionLimit) { CheckRange(8.2e5, 1'000'000, 4); }

// Next to a multiple of pi/2 the reduced argument cancels: the second and third rounds of the
// reduction exist for these. Every double within 64 ulps of k pi/2, k up to 2^19.
TEST(TrigTest, WithinOneUlpNextToMultiplesOfHalfPi) {
  double worst = 0.0, at = 0.0;
  for (int k = 1; k < (1 << 19); k = k < 64 ? k + 1 : k * 3 / 2) {
    const double center = k * (std::numbers::pi / 2);
    double x = center;
    for (int i = 0; i < 64; ++i) x = std::nextafter(x, 0.0);
    for (int i = 0; i < 129; ++i, x = std::nextafter(x, 1e300)) {
      const SinCosValue v = SinCos(x);
      const double e = std::max(SinErrorUlps(x, v.s), CosErrorUlps(x, v.c));
      if (e > worst) worst = e, at = x;
    }
  }
  EXPECT_LE(worst, kMaxUlps) << "at x = " << at;
}

TEST(TrigTest, AgreesWithTheLibraryToOneUlp) {
  // glibc is also within 1 ulp; two faithful roundings differ by at most one ulp.
  for (int i = 0; i < 200000; ++i) {
    const double x = 100.0 * (2.0 * UniformOpen(Mix64(SplitSeed(5, i))) - 1.0);
    const SinCosValue v = SinCos(x);
    ASSERT_LE(std::abs(v.s - std::sin(x)), UlpOf(std::sin(x))) << x;
    ASSERT_LE(std::abs(v.c - std::cos(x)), UlpOf(std::cos(x))) << x;
  }
}

TEST(TrigTest, ExactValuesAndSymmetry) {
  EXPECT_EQ(SinCos(0.0).s, 0.0);
  EXPECT_EQ(SinCos(0.0).c, 1.0);
  EXPECT_TRUE(std::signbit(SinCos(-0.0).s));  // sin(-0) = -0
  EXPECT_EQ(SinCos(1e-300).s, 1e-300);
  EXPECT_EQ(SinCos(1e-300).c, 1.0);
  for (int i = 0; i < 10000; ++i) {
    const double x = 1e3 * UniformOpen(Mix64(SplitSeed(6, i)));
    ASSERT_EQ(SinCos(-x).s, -SinCos(x).s) << x;  // odd
    ASSERT_EQ(SinCos(-x).c, SinCos(x).c) << x;   // even
  }
}

TEST(TrigTest, LargeAndNonFiniteArgumentsGoToTheLibrary) {
  for (const double x : {1e6, -3.5e7, 1e300}) {
    EXPECT_EQ(SinCos(x).s, std::sin(x)) << x;
    EXPECT_EQ(SinCos(x).c, std::cos(x)) << x;
  }
  EXPECT_TRUE(std::isnan(SinCos(std::numeric_limits<double>::quiet_NaN()).s));
  EXPECT_TRUE(std::isnan(SinCos(std::numeric_limits<double>::infinity()).c));
}

}  // namespace
}  // namespace quadtune
