// The arithmetic behind the report's figures and tables: step-response numbers of a setpoint
// scenario (report/step_response.h) against closed forms, and the envelope that draws a fast
// signal (report/plots.h).
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "report/plots.h"
#include "report/step_response.h"

namespace quadtune::report {
namespace {

// A sample period of 1 ms: crossings are interpolated linearly, so on a smooth response they
// are exact to within the curvature over one sample, (dt^2/8) max|e''| / |e'|, which is below
// 1e-6 s for the responses here; kTime leaves a factor 10 above that.
constexpr double kDt = 1e-3;
constexpr double kTime = 1e-5;

std::vector<double> Times(double t_end) {
  std::vector<double> t;
  for (int i = 0; i * kDt <= t_end + 1e-12; ++i) t.push_back(i * kDt);
  return t;
}

TEST(StepResponseTest, FirstOrderResponseHasTheClosedFormRiseAndSettlingTimes) {
  // e(t) = e0 exp(-t / T): y = 1 - exp(-t/T), so t(10%) = T ln(10/9), t(90%) = T ln 10,
  // settling into 2% at T ln 50, no overshoot.
  const double T = 0.4, e0 = -0.3;
  const std::vector<double> t = Times(5.0);
  std::vector<double> e;
  for (double ti : t) e.push_back(e0 * std::exp(-ti / T));
  const auto r = MeasureStep(t, e, 1e-3);
  ASSERT_TRUE(r);
  EXPECT_DOUBLE_EQ(r->step, e0);
  ASSERT_TRUE(r->rise_time);
  EXPECT_NEAR(*r->rise_time, T * (std::log(10.0) - std::log(10.0 / 9.0)), kTime);
  ASSERT_TRUE(r->settling_time);
  EXPECT_NEAR(*r->settling_time, T * std::log(50.0), kTime);
  EXPECT_EQ(r->overshoot, 0.0);
}

TEST(StepResponseTest, UnderdampedSecondOrderHasItsClosedFormOvershoot) {
  // e(t) = e0 exp(-z w t) (cos(wd t) + z/sqrt(1-z^2) sin(wd t)): the unit step response of
  // w^2/(s^2 + 2 z w s + w^2), whose overshoot is exp(-pi z / sqrt(1 - z^2)).
  const double z = 0.3, w = 4.0, e0 = 0.5;
  const double wd = w * std::sqrt(1 - z * z);
  const std::vector<double> t = Times(12.0);
  std::vector<double> e;
  for (double ti : t) {
    e.push_back(e0 * std::exp(-z * w * ti) * (std::cos(wd * ti) + z / std::sqrt(1 - z * z) * std::sin(wd * ti)));
  }
  const auto r = MeasureStep(t, e, 1e-3);
  ASSERT_TRUE(r);
  // The peak is sampled, not interpolated: exact to within (dt wd)^2 / 2 of the overshoot.
  const double expected = std::exp(-M_PI * z / std::sqrt(1 - z * z));
  EXPECT_NEAR(r->overshoot, expected, expected * (kDt * wd) * (kDt * wd));
  ASSERT_TRUE(r->settling_time);
  // The 2% envelope bound 4/(z w) is an upper estimate; the true settling is within one period of it.
  EXPECT_LT(*r->settling_time, std::log(50.0 / std::sqrt(1 - z * z)) / (z * w) + 1e-9);
  EXPECT_GT(*r->settling_time, std::log(50.0 / std::sqrt(1 - z * z)) / (z * w) - 2 * M_PI / wd);
  // After it, every sample is inside the band; just before it, one is not.
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] > *r->settling_time + kDt) {
      EXPECT_LE(std::abs(e[i] / e0), 0.02 + 1e-12) << t[i];
    }
  }
  bool outside_before = false;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < *r->settling_time && std::abs(e[i] / e0) > 0.02) outside_before = true;
  }
  EXPECT_TRUE(outside_before);
}

TEST(StepResponseTest, NoStepNoRiseAndUnsettledAreSaid) {
  const std::vector<double> t = {0.0, 1.0, 2.0};
  EXPECT_FALSE(MeasureStep(t, {1e-4, 0.0, 0.0}, 1e-3)) << "a step below min_step is no step";
  EXPECT_FALSE(MeasureStep({0.0}, {1.0}, 1e-3)) << "one sample is no response";
  const auto slow = MeasureStep(t, {1.0, 0.8, 0.5}, 1e-3);  // reaches 50%: no rise, not settled
  ASSERT_TRUE(slow);
  EXPECT_FALSE(slow->rise_time);
  EXPECT_FALSE(slow->settling_time);
  EXPECT_DOUBLE_EQ(slow->final_error, 0.5);
  // A planted fault: a response that ends outside the band after entering it is unsettled.
  const auto leaves = MeasureStep({0.0, 1.0, 2.0, 3.0}, {1.0, 0.0, 0.0, 0.1}, 1e-3);
  ASSERT_TRUE(leaves);
  EXPECT_FALSE(leaves->settling_time);
}

TEST(EnvelopeTest, BandHoldsEachSlicesMinimumAndMaximum) {
  std::vector<double> x, y;
  for (int i = 0; i < 1000; ++i) {
    x.push_back(i * 0.01);
    y.push_back(std::sin(2 * M_PI * 4.0 * x.back()) + (i == 500 ? 5.0 : 0.0));
  }
  const Series band = Envelope(x, y, 10, "s", 1);
  ASSERT_EQ(band.kind, SeriesKind::kBand);
  ASSERT_EQ(band.x.size(), 10u);
  ASSERT_EQ(band.y2.size(), 10u);
  for (std::size_t c = 0; c < 10; ++c) {
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (i * 10 / x.size() == c) {
        lo = std::min(lo, y[i]);
        hi = std::max(hi, y[i]);
      }
    }
    EXPECT_DOUBLE_EQ(band.y[c], lo) << c;
    EXPECT_DOUBLE_EQ(band.y2[c], hi) << c;
  }
  EXPECT_DOUBLE_EQ(band.y2[5], y[500]) << "a spike stays in the band";
}

TEST(EnvelopeTest, OnlyFastSignalsAreTooFastToDraw) {
  std::vector<double> slow, fast;
  for (int i = 0; i < 400; ++i) {
    slow.push_back(std::sin(2 * M_PI * 0.2 * i * 0.05));  // 4 periods in 20 s: 8 turns
    fast.push_back(std::sin(2 * M_PI * 4.0 * i * 0.05));  // 80 periods: 160 turns
  }
  EXPECT_FALSE(TooFastToDraw(slow, 400));
  EXPECT_TRUE(TooFastToDraw(fast, 400));
  EXPECT_FALSE(TooFastToDraw(fast, 800)) << "at twice the width 80 periods can be seen apart";
}

}  // namespace
}  // namespace quadtune::report
