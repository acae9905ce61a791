#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "scenario/scenario.h"
#include "test_utils/matrices_near.h"
#include "test_utils/tolerances.h"

namespace quadtune::scenario {
namespace {

using quadtune::testing::kStatSigmas;
using quadtune::testing::MatricesNear;

MeasurementNoise PaperNoise(std::uint64_t seed) {
  return MeasurementNoise{.q_variance = 1e-3, .q_dot_variance = 4e-3, .seed = seed};
}

TEST(MeasurementNoiseTest, EnabledWhenAnyVarianceIsPositive) {
  EXPECT_FALSE(MeasurementNoise{}.enabled());
  EXPECT_TRUE((MeasurementNoise{.q_variance = 1e-3}).enabled());
  EXPECT_TRUE((MeasurementNoise{.q_dot_variance = 1e-3}).enabled());
}

TEST(MeasurementNoiseTest, SameSeedAndIndexGiveTheSameNumbers) {
  const MeasurementNoise a = PaperNoise(11), b = PaperNoise(11);
  for (std::uint64_t k : {0ull, 1ull, 17ull, 123456789ull}) {
    Eigen::Vector3d q1, qd1, q2, qd2;
    a.Sample(k, &q1, &qd1);
    b.Sample(k, &q2, &qd2);
    EXPECT_TRUE(MatricesNear(q1, q2, 0.0));
    EXPECT_TRUE(MatricesNear(qd1, qd2, 0.0));
  }
  // Order of evaluation does not matter: sample 5 after sample 9 is still sample 5.
  Eigen::Vector3d q5, qd5, q9, qd9, q5b, qd5b;
  a.Sample(5, &q5, &qd5);
  a.Sample(9, &q9, &qd9);
  a.Sample(5, &q5b, &qd5b);
  EXPECT_TRUE(MatricesNear(q5, q5b, 0.0));
}

TEST(MeasurementNoiseTest, DifferentSeedsAndIndicesGiveDifferentNumbers) {
  Eigen::Vector3d q1, qd1, q2, qd2, q3, qd3;
  PaperNoise(11).Sample(3, &q1, &qd1);
  PaperNoise(12).Sample(3, &q2, &qd2);
  PaperNoise(11).Sample(4, &q3, &qd3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NE(q1[i], q2[i]);
    EXPECT_NE(qd1[i], qd2[i]);
    EXPECT_NE(q1[i], q3[i]);
    EXPECT_NE(q1[i], qd1[i]);
  }
}

TEST(MeasurementNoiseTest, ZeroVarianceGivesZeroNoise) {
  const MeasurementNoise n{.q_variance = 0.0, .q_dot_variance = 2e-3, .seed = 5};
  Eigen::Vector3d q, qd;
  n.Sample(7, &q, &qd);
  EXPECT_TRUE(q.isZero(0.0));
  EXPECT_FALSE(qd.isZero(0.0));
}

TEST(MeasurementNoiseTest, SampleMomentsMatchTheVariance) {
  // Over N independent N(0, s2) draws: the sample mean has standard deviation sqrt(s2 / N), the
  // sample variance sqrt(2 s2^2 / (N - 1)), and the sample correlation of two independent
  // components 1 / sqrt(N). Each check allows kStatSigmas of its estimator.
  const int N = 20000;
  const MeasurementNoise noise = PaperNoise(2022);
  Eigen::Matrix<double, 6, 1> sum = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 6> sum2 = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> prev = Eigen::Matrix<double, 6, 1>::Zero();
  double lag_sum = 0.0;
  for (int k = 0; k < N; ++k) {
    Eigen::Vector3d q, qd;
    noise.Sample(static_cast<std::uint64_t>(k), &q, &qd);
    Eigen::Matrix<double, 6, 1> x;
    x << q, qd;
    sum += x;
    sum2 += x * x.transpose();
    if (k > 0) lag_sum += x[0] * prev[0];
    prev = x;
  }
  const double n = N;
  const double var[6] = {1e-3, 1e-3, 1e-3, 4e-3, 4e-3, 4e-3};
  for (int i = 0; i < 6; ++i) {
    const double mean = sum[i] / n;
    const double s2 = (sum2(i, i) - n * mean * mean) / (n - 1);
    EXPECT_NEAR(mean, 0.0, kStatSigmas * std::sqrt(var[i] / n)) << i;
    EXPECT_NEAR(s2, var[i], kStatSigmas * var[i] * std::sqrt(2.0 / (n - 1))) << i;
    for (int j = i + 1; j < 6; ++j) {
      const double corr = sum2(i, j) / n / std::sqrt(var[i] * var[j]);
      EXPECT_NEAR(corr, 0.0, kStatSigmas / std::sqrt(n)) << i << ", " << j;
    }
  }
  // Successive samples are independent too.
  EXPECT_NEAR(lag_sum / (n - 1) / var[0], 0.0, kStatSigmas / std::sqrt(n - 1));
}

}  // namespace
}  // namespace quadtune::scenario
