#include "model/plant.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "test_utils/matrices_near.h"
#include "test_utils/paper_problem.h"
#include "test_utils/tolerances.h"

namespace quadtune::model {
namespace {

using quadtune::testing::kRoundoffTol;
using quadtune::testing::MatricesNear;

TEST(ThrustDirectionTest, EqualsThirdColumnOfZyxRotationAtRandomAngles) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::Vector3d q(angle(rng), angle(rng), angle(rng));
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(q[2], Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(q[1], Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(q[0], Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    ASSERT_TRUE(MatricesNear(ThrustDirection<double>(q), R.col(2), kRoundoffTol))
        << "q = " << q.transpose();
  }
}

TEST(ThrustDirectionTest, IsAUnitVector) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> angle(-4.0, 4.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d q(angle(rng), angle(rng), angle(rng));
    EXPECT_NEAR(ThrustDirection<double>(q).norm(), 1.0, kRoundoffTol);
  }
}

TEST(PlantTest, HoverIsAnEquilibrium) {
  const Airframe a = quadtune::testing::PaperAirframe();
  for (const double psi : {0.0, 0.7, -2.5}) {
    RigidState x;
    x.p = {1.0, -2.0, 3.0};
    x.q = {0.0, 0.0, psi};
    Eigen::Vector3d p_ddot, q_ddot;
    PlantAccelerations(a,
                       x,
                       a.m * a.g,
                       Eigen::Vector3d::Zero(),
                       Eigen::Vector3d::Zero(),
                       Eigen::Vector3d::Zero(),
                       &p_ddot,
                       &q_ddot);
    // m g / m - g is within an ulp of g of zero.
    EXPECT_TRUE(MatricesNear(p_ddot, Eigen::Vector3d::Zero(), kRoundoffTol)) << "psi = " << psi;
    EXPECT_TRUE(MatricesNear(q_ddot, Eigen::Vector3d::Zero(), 0.0)) << "psi = " << psi;
  }
}

TEST(PlantTest, PitchTiltsThrustTowardsPositiveXAndDisturbancesAddAsAccelerations) {
  Airframe a;
  a.m = 2.0;
  a.g = 9.8;
  a.J = {0.5, 0.25, 2.0};
  RigidState x;
  const double theta = std::numbers::pi / 6.0;
  x.q = {0.0, theta, 0.0};
  const double F = 20.0;  // F/m = 10
  const Eigen::Vector3d d(0.5, -1.0, 2.0);
  const Eigen::Vector3d tau(1.0, -1.0, 4.0), tau_d(0.1, 0.2, 0.3);
  Eigen::Vector3d p_ddot, q_ddot;
  PlantAccelerations(a, x, F, tau, d, tau_d, &p_ddot, &q_ddot);
  // Hand computation: R = [sin(30 deg), 0, cos(30 deg)] = [0.5, 0, sqrt(3)/2].
  EXPECT_TRUE(MatricesNear(
      p_ddot, Eigen::Vector3d(5.0 + 0.5, -1.0, 5.0 * std::sqrt(3.0) + 2.0 - 9.8), kRoundoffTol));
  // q' = 0: no gyroscopic term; tau / J = [2, -4, 2]; tau_d is already an angular acceleration.
  EXPECT_TRUE(MatricesNear(q_ddot, Eigen::Vector3d(2.1, -3.8, 2.3), kRoundoffTol));
}

TEST(PlantTest, RollTiltsThrustTowardsNegativeYAtZeroYaw) {
  Airframe a;
  a.m = 1.0;
  RigidState x;
  x.q = {std::numbers::pi / 2.0, 0.0, 0.0};  // thrust along -y: R = [0, -sin(phi), 0]
  Eigen::Vector3d p_ddot, q_ddot;
  PlantAccelerations(a,
                     x,
                     3.0,
                     Eigen::Vector3d::Zero(),
                     Eigen::Vector3d::Zero(),
                     Eigen::Vector3d::Zero(),
                     &p_ddot,
                     &q_ddot);
  EXPECT_TRUE(MatricesNear(p_ddot, Eigen::Vector3d(0.0, -3.0, -a.g), kRoundoffTol));
}

TEST(GyroscopicTest, MatchesHandComputedCase) {
  // J = (1, 2, 3), q' = (4, 5, 6):
  //   (Jyy - Jzz) theta' psi' = (2 - 3) * 5 * 6 = -30
  //   (Jzz - Jxx) phi' psi'   = (3 - 1) * 4 * 6 = 48
  //   (Jxx - Jyy) phi' theta' = (1 - 2) * 4 * 5 = -20
  const Eigen::Vector3d C =
      Gyroscopic<double>(Eigen::Vector3d(1.0, 2.0, 3.0), Eigen::Vector3d(4.0, 5.0, 6.0));
  EXPECT_TRUE(MatricesNear(C, Eigen::Vector3d(-30.0, 48.0, -20.0), 0.0));
}

TEST(GyroscopicTest, EntersTheRotationalDynamicsDividedByInertia) {
  Airframe a;
  a.J = {1.0, 2.0, 4.0};
  RigidState x;
  x.q_dot = {1.0, 2.0, 3.0};
  Eigen::Vector3d p_ddot, q_ddot;
  PlantAccelerations(a,
                     x,
                     0.0,
                     Eigen::Vector3d::Zero(),
                     Eigen::Vector3d::Zero(),
                     Eigen::Vector3d::Zero(),
                     &p_ddot,
                     &q_ddot);
  // C = [(2-4)*2*3, (4-1)*1*3, (1-2)*1*2] = [-12, 9, -2]; / J = [-12, 4.5, -0.5].
  EXPECT_TRUE(MatricesNear(q_ddot, Eigen::Vector3d(-12.0, 4.5, -0.5), kRoundoffTol));
}

}  // namespace
}  // namespace quadtune::model
