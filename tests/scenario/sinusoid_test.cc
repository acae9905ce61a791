#include "scenario/sinusoid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "test_utils/tolerances.h"

namespace quadtune::scenario {
namespace {

using quadtune::testing::kClosedFormTol;

// 0.3 + 2 sin(3 t + 0.4) + 0.5 sin(7 t - 1).
SinusoidSignal TwoTerms() {
  return SinusoidSignal{.offset = 0.3, .terms = {{2.0, 3.0, 0.4}, {0.5, 7.0, -1.0}}};
}

// sum |A| w^n, computed here rather than by the code under test.
double HandBound(int n) { return 2.0 * std::pow(3.0, n) + 0.5 * std::pow(7.0, n); }

TEST(SinusoidSignalTest, ValueAndDerivativesMatchTheClosedForm) {
  const SinusoidSignal s = TwoTerms();
  for (double t = -3.0; t <= 10.0; t += 0.37) {
    double d[4];
    s.Derivatives(t, d);
    const double a1 = 3 * t + 0.4, a2 = 7 * t - 1.0;
    EXPECT_NEAR(d[0], 0.3 + 2 * std::sin(a1) + 0.5 * std::sin(a2), kClosedFormTol);
    EXPECT_NEAR(d[1], 6 * std::cos(a1) + 3.5 * std::cos(a2), kClosedFormTol);
    EXPECT_NEAR(d[2], -18 * std::sin(a1) - 24.5 * std::sin(a2), kClosedFormTol * 10);
    EXPECT_NEAR(d[3], -54 * std::cos(a1) - 171.5 * std::cos(a2), kClosedFormTol * 100);
  }
}

TEST(SinusoidSignalTest, DerivativesAgreeWithCentralFiniteDifferences) {
  // (f(t+h) - f(t-h)) / 2h = f'(t) + h^2/6 f'''(xi): truncation <= h^2/6 sup|f^(n+2)| when
  // differencing f^(n-1) to get f^(n). Rounding: each value carries ~1e-14 relative error
  // (argument w t rounded at |t| <= 10, plus the sum), so the quotient carries
  // 2 * 1e-14 * sup|f^(n-1)| / (2h). The tolerance is the sum of both.
  const SinusoidSignal s = TwoTerms();
  const double h = 1e-4;
  for (double t = -3.0; t <= 10.0; t += 0.29) {
    double lo[4], hi[4], mid[4];
    s.Derivatives(t - h, lo);
    s.Derivatives(t + h, hi);
    s.Derivatives(t, mid);
    for (int n = 1; n <= 3; ++n) {
      const double fd = (hi[n - 1] - lo[n - 1]) / (2 * h);
      const double tol = h * h / 6.0 * HandBound(n + 2) + 1e-14 * (0.3 + HandBound(n - 1)) / h;
      EXPECT_NEAR(mid[n], fd, tol) << "n = " << n << ", t = " << t;
    }
  }
}

TEST(SinusoidSignalTest, DerivativeBoundIsTheTriangleInequalityBound) {
  const SinusoidSignal s = TwoTerms();
  EXPECT_DOUBLE_EQ(s.DerivativeBound(0), 0.3 + 2.5);
  for (int n = 1; n <= 3; ++n) EXPECT_DOUBLE_EQ(s.DerivativeBound(n), HandBound(n)) << n;
  // Negative amplitudes and offsets count by their magnitude.
  const SinusoidSignal neg{.offset = -1.0, .terms = {{-2.0, 3.0, 0.0}}};
  EXPECT_DOUBLE_EQ(neg.DerivativeBound(0), 3.0);
  EXPECT_DOUBLE_EQ(neg.DerivativeBound(2), 18.0);
}

TEST(SinusoidSignalTest, DerivativeBoundIsAtLeastTheSampledSupremum) {
  const SinusoidSignal s = TwoTerms();
  double sup[4] = {0, 0, 0, 0};
  for (int i = 0; i <= 200000; ++i) {
    double d[4];
    s.Derivatives(-50.0 + 1e-3 * i, d);  // 150 s, many periods of both terms
    for (int n = 0; n < 4; ++n) sup[n] = std::max(sup[n], std::abs(d[n]));
  }
  for (int n = 0; n < 4; ++n) {
    EXPECT_GE(s.DerivativeBound(n), sup[n]) << n;
    // And it is not vacuous: the two incommensurate terms nearly align within 150 s.
    EXPECT_GE(sup[n], 0.9 * s.DerivativeBound(n)) << n;
  }
}

TEST(SinusoidSignalTest, DerivativeBoundEqualsTheSupremumForASingleTerm) {
  // Sampling one period at spacing dt misses the peak of A w^n cos(.) by at most half a spacing
  // in phase, delta = w dt / 2, so the sampled max is >= A w^n cos(delta) >= A w^n (1 - delta^2/2).
  const double A = 1.7, w = 2.3, offset = -0.4;
  const SinusoidSignal s{.offset = offset, .terms = {{A, w, 0.9}}};
  const int samples = 100000;
  const double period = 2 * std::numbers::pi / w, dt = period / samples;
  const double delta = w * dt / 2;
  double sup[4] = {0, 0, 0, 0};
  for (int i = 0; i <= samples; ++i) {
    double d[4];
    s.Derivatives(i * dt, d);
    for (int n = 0; n < 4; ++n) sup[n] = std::max(sup[n], std::abs(d[n]));
  }
  for (int n = 0; n < 4; ++n) {
    const double bound = s.DerivativeBound(n);
    EXPECT_GE(bound, sup[n] - 1e-15 * bound) << n;
    EXPECT_NEAR(sup[n], bound, bound * delta * delta / 2 + 1e-15 * bound) << n;
  }
}

TEST(SinusoidSignalTest, ZeroFrequencyTermIsAConstant) {
  const SinusoidSignal s{.offset = 0.0, .terms = {{2.0, 0.0, std::numbers::pi / 6}}};
  double d[4];
  s.Derivatives(12.3, d);
  EXPECT_NEAR(d[0], 1.0, kClosedFormTol);
  EXPECT_EQ(d[1], 0.0);
  EXPECT_EQ(d[2], 0.0);
  EXPECT_EQ(d[3], 0.0);
  EXPECT_EQ(s.DerivativeBound(1), 0.0);
}

}  // namespace
}  // namespace quadtune::scenario
