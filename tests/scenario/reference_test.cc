#include "scenario/reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "test_utils/matrices_near.h"
#include "test_utils/tolerances.h"

namespace quadtune::scenario {
namespace {

using quadtune::testing::kClosedFormTol;
using quadtune::testing::MatricesNear;
constexpr double pi = std::numbers::pi;

TEST(ReferenceTest, HaPark2022MatchesTheClosedFormOfSection4) {
  const Reference ref = Reference::HaPark2022();
  EXPECT_EQ(ref.kind(), "ha_park_2022");
  const double w = pi / 10, wz = pi / 60;
  for (double t = 0.0; t <= 100.0; t += 0.731) {
    const ReferenceSample r = ref.Sample(t);
    const double c = std::cos(w * t), s = std::sin(w * t), cz = std::cos(wz * t),
                 sz = std::sin(wz * t);
    EXPECT_TRUE(MatricesNear(r.p, Eigen::Vector3d(5 * c, 4 * s, 5 * sz), kClosedFormTol)) << t;
    EXPECT_TRUE(
        MatricesNear(r.v, Eigen::Vector3d(-5 * w * s, 4 * w * c, 5 * wz * cz), kClosedFormTol))
        << t;
    EXPECT_TRUE(MatricesNear(
        r.a, Eigen::Vector3d(-5 * w * w * c, -4 * w * w * s, -5 * wz * wz * sz), kClosedFormTol))
        << t;
    EXPECT_TRUE(
        MatricesNear(r.j,
                     Eigen::Vector3d(5 * w * w * w * s, -4 * w * w * w * c, -5 * wz * wz * wz * cz),
                     kClosedFormTol))
        << t;
    EXPECT_DOUBLE_EQ(r.psi, pi / 4);
    EXPECT_EQ(r.psi_dot, 0.0);
    EXPECT_EQ(r.psi_ddot, 0.0);
    EXPECT_EQ(r.psi_dddot, 0.0);
  }
}

TEST(ReferenceTest, HaPark2022StartsAtTheDocumentedPoint) {
  const ReferenceSample r = Reference::HaPark2022().Sample(0.0);
  EXPECT_TRUE(MatricesNear(r.p, Eigen::Vector3d(5.0, 0.0, 0.0), kClosedFormTol));
}

TEST(ReferenceTest, SetpointIsConstantWithZeroDerivatives) {
  const Reference ref = Reference::Setpoint(Eigen::Vector3d(1.0, -2.0, 3.5), 0.3);
  EXPECT_EQ(ref.kind(), "setpoint");
  for (double t : {0.0, 1.0, 123.4}) {
    const ReferenceSample r = ref.Sample(t);
    EXPECT_TRUE(MatricesNear(r.p, Eigen::Vector3d(1.0, -2.0, 3.5), 0.0));
    EXPECT_TRUE(r.v.isZero() && r.a.isZero() && r.j.isZero());
    EXPECT_EQ(r.psi, 0.3);
    EXPECT_EQ(r.psi_dot, 0.0);
  }
  const ReferenceBounds b = ref.Bounds();
  EXPECT_DOUBLE_EQ(b.p[0], Eigen::Vector3d(1.0, -2.0, 3.5).norm());
  EXPECT_EQ(b.p[1], 0.0);
  EXPECT_EQ(b.psi[0], 0.3);
  EXPECT_DOUBLE_EQ(b.mu1(), Eigen::Vector3d(1.0, -2.0, 3.5).norm() + 0.3);
}

TEST(ReferenceTest, CircleMatchesTheClosedForm) {
  const Eigen::Vector3d center(1.0, 2.0, 3.0);
  const double R = 2.5, w = 0.8;
  const Reference ref = Reference::Circle(center, R, w, -0.5);
  EXPECT_EQ(ref.kind(), "circle");
  for (double t = 0.0; t <= 30.0; t += 0.47) {
    const ReferenceSample r = ref.Sample(t);
    const double c = std::cos(w * t), s = std::sin(w * t);
    EXPECT_TRUE(MatricesNear(r.p, center + Eigen::Vector3d(R * c, R * s, 0.0), kClosedFormTol))
        << t;
    EXPECT_TRUE(MatricesNear(r.v, Eigen::Vector3d(-R * w * s, R * w * c, 0.0), kClosedFormTol))
        << t;
    EXPECT_TRUE(MatricesNear(r.a, -w * w * Eigen::Vector3d(R * c, R * s, 0.0), kClosedFormTol))
        << t;
    EXPECT_TRUE(MatricesNear(r.j, w * w * w * Eigen::Vector3d(R * s, -R * c, 0.0), kClosedFormTol))
        << t;
    // On the circle: constant distance from the centre, speed R w.
    EXPECT_NEAR((r.p - center).norm(), R, kClosedFormTol);
    EXPECT_NEAR(r.v.norm(), R * w, kClosedFormTol);
    EXPECT_EQ(r.psi, -0.5);
  }
}

TEST(ReferenceTest, LissajousMatchesTheClosedForm) {
  const Eigen::Vector3d center(0.5, -1.0, 2.0), A(2.0, 1.0, 0.25), w(0.6, 1.2, 0.3),
      phase(0.1, -0.7, 1.3);
  const Reference ref = Reference::Lissajous(center, A, w, phase, 0.2);
  EXPECT_EQ(ref.kind(), "lissajous");
  for (double t = 0.0; t <= 40.0; t += 0.53) {
    const ReferenceSample r = ref.Sample(t);
    for (int i = 0; i < 3; ++i) {
      const double arg = w[i] * t + phase[i];
      EXPECT_NEAR(r.p[i], center[i] + A[i] * std::sin(arg), kClosedFormTol);
      EXPECT_NEAR(r.v[i], A[i] * w[i] * std::cos(arg), kClosedFormTol);
      EXPECT_NEAR(r.a[i], -A[i] * w[i] * w[i] * std::sin(arg), kClosedFormTol);
      EXPECT_NEAR(r.j[i], -A[i] * w[i] * w[i] * w[i] * std::cos(arg), kClosedFormTol);
    }
  }
}

TEST(ReferenceTest, FigureEightCrossesTheCentreTwicePerPeriod) {
  // omega = [w, 2w, 0]: x = sin(w t), y = sin(2 w t) both vanish at t = k pi / w.
  const double w = 0.5;
  const Reference ref = Reference::Lissajous(Eigen::Vector3d::Zero(),
                                             Eigen::Vector3d(3.0, 1.5, 0.0),
                                             Eigen::Vector3d(w, 2 * w, 0.0),
                                             Eigen::Vector3d::Zero(),
                                             0.0);
  for (int k = 0; k < 4; ++k) {
    EXPECT_TRUE(MatricesNear(ref.Sample(k * pi / w).p, Eigen::Vector3d::Zero(), kClosedFormTol))
        << k;
  }
}

TEST(ReferenceTest, HaPark2022BoundsAreTheNormsOfThePerAxisBounds) {
  const ReferenceBounds b = Reference::HaPark2022().Bounds();
  const double w = pi / 10, wz = pi / 60;
  for (int n = 0; n < 4; ++n) {
    const Eigen::Vector3d axis(5 * std::pow(w, n), 4 * std::pow(w, n), 5 * std::pow(wz, n));
    EXPECT_DOUBLE_EQ(b.p[n], axis.norm()) << n;
  }
  EXPECT_DOUBLE_EQ(b.psi[0], pi / 4);
  EXPECT_EQ(b.psi[1], 0.0);
  double sum = pi / 4;
  for (int n = 0; n < 4; ++n) sum += b.p[n];
  EXPECT_DOUBLE_EQ(b.mu1(), sum);
}

TEST(ReferenceTest, BoundsAreAtLeastTheSampledSupremaOfTheNorms) {
  const Reference ref = Reference::HaPark2022();
  const ReferenceBounds b = ref.Bounds();
  double sup[4] = {0, 0, 0, 0};
  for (double t = 0.0; t <= 120.0; t += 0.01) {  // one period of the slowest axis
    const ReferenceSample r = ref.Sample(t);
    sup[0] = std::max(sup[0], r.p.norm());
    sup[1] = std::max(sup[1], r.v.norm());
    sup[2] = std::max(sup[2], r.a.norm());
    sup[3] = std::max(sup[3], r.j.norm());
  }
  for (int n = 0; n < 4; ++n) EXPECT_GE(b.p[n], sup[n]) << n;
}

}  // namespace
}  // namespace quadtune::scenario
