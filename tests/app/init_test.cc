// `quadtune init` (app/init.h): every mission and layout gives a problem that loads and that
// check finds no pitfall in; the numbers asked for are the numbers written; a hand-over start
// is on the path with the attitude its thrust needs; estimates are within what they claim; bad
// requests name their option.
#include "app/init.h"

#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>
#include <string>

#include "app/diagnose.h"
#include "common/errors.h"
#include "problem/problem.h"

namespace quadtune::app {
namespace {

// The file writes 8 significant digits (init.cc Num): a number read back is within 1e-7
// relative of the one computed (half a unit in the 8th digit is 5e-8).
constexpr double kWritten = 1e-7;

InitSpec Spec(double mass = 2.2, double arm = 0.275) {
  InitSpec s;
  s.name = "test_quad";
  s.mass = mass;
  s.arm_length = arm;
  return s;
}

std::string ErrorOf(const InitSpec& s) {
  try {
    (void)InitProblem(s);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Init, EveryMissionAndLayoutLoadsWithoutAPitfall) {
  for (const char* mission : {"circle", "figure8", "hover"}) {
    for (model::RotorLayout layout : {model::RotorLayout::kQuadPlus, model::RotorLayout::kQuadX,
                                      model::RotorLayout::kHexaX, model::RotorLayout::kOctaX}) {
      for (double mass : {0.03, 1.5, 2.2, 12.0}) {
        InitSpec s = Spec(mass, mass < 0.1 ? 0.046 : 0.1 + 0.05 * mass);
        ASSERT_TRUE(ParseInitMission(mission, &s.mission));
        s.layout = layout;
        const InitResult r = InitProblem(s);
        const problem::Problem p = problem::LoadProblemString(r.yaml, "init.yaml");
        EXPECT_EQ(p.name, "test_quad");
        EXPECT_EQ(p.airframe.layout, layout);
        EXPECT_EQ(p.scenarios.size(), 2u);
        EXPECT_TRUE(p.tuning.present);
        EXPECT_TRUE(r.warnings.empty()) << mission << " " << mass << ": " << r.warnings[0];
        EXPECT_TRUE(Diagnose(p).warnings.empty());
      }
    }
  }
}

TEST(Init, TheNumbersAskedForAreTheNumbersWritten) {
  InitSpec s = Spec();
  s.thrust_to_weight = 2.5;
  s.rotor_speed_max = 1200;
  s.inertia = Eigen::Vector3d(0.04, 0.045, 0.08);
  problem::Problem p = problem::LoadProblemString(InitProblem(s).yaml, "init.yaml");
  EXPECT_NEAR(p.airframe.MaxThrust() / p.airframe.HoverThrust(), 2.5, 2.5 * kWritten);
  EXPECT_DOUBLE_EQ(p.airframe.w_max, 1200);
  EXPECT_DOUBLE_EQ(p.airframe.J[1], 0.045);
  EXPECT_DOUBLE_EQ(p.airframe.m, 2.2);
  EXPECT_DOUBLE_EQ(p.airframe.l, 0.275);
  // b given: thrust-to-weight follows from it, c from the stated ratio.
  s = Spec();
  s.lift_coefficient = 1.5e-5;
  const InitResult r = InitProblem(s);
  p = problem::LoadProblemString(r.yaml, "init.yaml");
  EXPECT_DOUBLE_EQ(p.airframe.b, 1.5e-5);
  EXPECT_NEAR(p.airframe.c, kDefaultDragRatio * 1.5e-5, 1.5e-5 * kDefaultDragRatio * kWritten);
  // Both estimates are listed (c and the inertia), b is not.
  ASSERT_EQ(r.assumptions.size(), 3u);  // c, inertia, path speed
  EXPECT_NE(r.assumptions[0].find("drag_coefficient"), std::string::npos);
  EXPECT_NE(r.assumptions[1].find("ESTIMATED"), std::string::npos);
  // The torque goal is half the roll/pitch authority check reports for the file.
  const Diagnosis d = Diagnose(p);
  double authority = 1e300;
  for (const Quantity& q : d.airframe) {
    if (q.name == "roll_torque_authority" || q.name == "pitch_torque_authority") authority = std::min(authority, q.value);
  }
  bool found = false;
  for (const cost::Goal& g : p.tuning.objective.goals) {
    if (g.metric == "torque_abs_max") {
      found = true;
      EXPECT_NEAR(g.target, 0.5 * authority, 0.5 * authority * kWritten);
    }
  }
  EXPECT_TRUE(found);
}

TEST(Init, DisturbanceTorquesAreWrittenInNewtonMetresAndLoadDividedByTheInertia) {
  // torque_disturbance states its unit in its keys: init writes the centre-of-mass offset (1.2%
  // of the arm) and the propeller imbalance (70% of its moment) as torques.
  const InitSpec s = Spec();
  const InitResult r = InitProblem(s);
  EXPECT_NE(r.yaml.find("      constant_Nm: ["), std::string::npos) << r.yaml;
  EXPECT_NE(r.yaml.find("        - {axis: x, amplitude_Nm: "), std::string::npos) << r.yaml;
  EXPECT_EQ(r.yaml.find("torque_amplitude"), std::string::npos) << r.yaml;
  const problem::Problem p = problem::LoadProblemString(r.yaml, "init.yaml");
  const double com_torque = s.mass * p.airframe.g * 0.012 * s.arm_length;  // N m
  for (const scenario::Scenario& sc : p.scenarios) {
    const Eigen::Vector3d& J = p.airframe.J;
    EXPECT_NEAR(sc.tau_d.axes[0].offset * J[0], com_torque, kWritten * com_torque);
    EXPECT_NEAR(sc.tau_d.axes[1].offset * J[1], -com_torque, kWritten * com_torque);
    EXPECT_EQ(sc.tau_d.axes[2].offset, 0.0);
    ASSERT_EQ(sc.tau_d.axes[0].terms.size(), 1u);
    EXPECT_NEAR(sc.tau_d.axes[0].terms[0].amplitude * J[0], 0.7 * com_torque, kWritten * com_torque);
  }
}

TEST(Init, AHandOverStartsOnThePathWithTheAttitudeItsThrustNeeds) {
  for (const char* mission : {"circle", "figure8"}) {
    InitSpec s = Spec();
    ASSERT_TRUE(ParseInitMission(mission, &s.mission));
    s.speed = 3.0;
    const problem::Problem p = problem::LoadProblemString(InitProblem(s).yaml, "init.yaml");
    const scenario::Scenario& sc = p.scenarios[0];
    const scenario::ReferenceSample r0 = sc.reference.Sample(0.0);
    EXPECT_NEAR((sc.initial.p - r0.p).norm(), 0.0, 10 * kWritten) << mission;
    EXPECT_NEAR((sc.initial.p_dot - r0.v).norm(), 0.0, 10 * kWritten) << mission;
    EXPECT_NEAR(r0.v.norm(), 3.0, 3.0 * kWritten) << mission;
    // R(q) e3 of the plant (Z-Y-X), written out independently of init's inverse.
    const double ph = sc.initial.q[0], th = sc.initial.q[1], ps = sc.initial.q[2];
    const Eigen::Vector3d r3(std::cos(ps) * std::sin(th) * std::cos(ph) + std::sin(ps) * std::sin(ph),
                             std::sin(ps) * std::sin(th) * std::cos(ph) - std::cos(ps) * std::sin(ph),
                             std::cos(th) * std::cos(ph));
    const Eigen::Vector3d f = r0.a + p.airframe.g * Eigen::Vector3d::UnitZ() - sc.d.Value(0.0);
    // Angles are written in degrees with 8 digits: about 1e-7 rad.
    EXPECT_LT(r3.cross(f.normalized()).norm(), 1e-6) << mission;
    EXPECT_GT(r3.dot(f), 0.0);
    // The attitude the path needs turns with it, and the start turns with it (yaw held).
    EXPECT_GT(sc.initial.q_dot.head<2>().norm(), 0.01) << mission;
    EXPECT_EQ(sc.initial.q_dot[2], 0.0);
  }
  // The hover mission starts at rest, level, 0.98 m from its setpoint.
  InitSpec s = Spec();
  s.mission = InitMission::kHover;
  const problem::Problem p = problem::LoadProblemString(InitProblem(s).yaml, "init.yaml");
  EXPECT_EQ(p.scenarios[0].initial.p_dot, Eigen::Vector3d::Zero());
  EXPECT_NEAR((p.scenarios[0].initial.p - p.scenarios[0].reference.Sample(0).p).norm(), 0.985, 0.001);
}

TEST(Init, TheExtremesOfTheAcceptedRangeLoad) {
  // 5 g and 1 t, thrust-to-weight near both ends, a huge and a tiny radius: each file loads and
  // what the user gave is written exactly.
  for (const auto& [mass, arm] : {std::pair{0.005, 0.01}, std::pair{1000.0, 10.0}}) {
    for (double tw : {1.1, 20.0}) {
      for (double radius : {0.2, 1000.0}) {
        InitSpec s = Spec(mass, arm);
        s.thrust_to_weight = tw;
        s.radius = radius;
        s.drag_coefficient = 1.234567890123e-9;
        const problem::Problem p = problem::LoadProblemString(InitProblem(s).yaml, "init.yaml");
        EXPECT_DOUBLE_EQ(p.airframe.m, mass);
        EXPECT_EQ(p.airframe.c, 1.234567890123e-9);  // exactly as given
        EXPECT_GT(p.airframe.J.minCoeff(), 0.0);
      }
    }
  }
}

TEST(Init, TheInertiaEstimateIsWithinItsStatedThirtyPercentOnTheIris) {
  // PX4 SITL iris: 1.5 kg, rotors 0.2555 m from the centre, J = diag(0.029125, 0.029125, 0.055225).
  const problem::Problem p = problem::LoadProblemString(InitProblem(Spec(1.5, 0.2555)).yaml, "init.yaml");
  EXPECT_NEAR(p.airframe.J[0] / 0.029125, 1.0, 0.3);
  EXPECT_NEAR(p.airframe.J[2] / 0.055225, 1.0, 0.3);
}

TEST(Init, BadRequestsNameTheirOption) {
  InitSpec s = Spec(-1.0);
  EXPECT_NE(ErrorOf(s).find("--mass"), std::string::npos);
  s = Spec(1e-6, 0.001);  // below any multirotor: refused, not written with a zero inertia
  EXPECT_NE(ErrorOf(s).find("--mass"), std::string::npos);
  s = Spec();
  s.lift_coefficient = 1e-3;  // thrust-to-weight 185
  EXPECT_NE(ErrorOf(s).find("expected at most 20"), std::string::npos) << ErrorOf(s);
  s = Spec(2.2, 0.0);
  EXPECT_NE(ErrorOf(s).find("--arm-length"), std::string::npos);
  s = Spec();
  s.thrust_to_weight = 0.9;
  EXPECT_NE(ErrorOf(s).find("--thrust-to-weight"), std::string::npos);
  s = Spec();
  s.lift_coefficient = 1e-7;  // 4 * 1e-7 * 1e6 = 0.4 N for a 21.6 N vehicle
  EXPECT_NE(ErrorOf(s).find("thrust-to-weight 0.01853"), std::string::npos) << ErrorOf(s);
  s = Spec();
  s.lift_coefficient = 1e-5;
  s.thrust_to_weight = 2.0;
  EXPECT_NE(ErrorOf(s).find("give one"), std::string::npos);
  s = Spec();
  s.layout = model::RotorLayout::kCustom;
  EXPECT_NE(ErrorOf(s).find("--layout custom"), std::string::npos);
  s = Spec();
  s.speed = -1;
  EXPECT_NE(ErrorOf(s).find("--speed"), std::string::npos);
  s = Spec();
  s.name = "../escape";
  EXPECT_NE(ErrorOf(s).find("name"), std::string::npos);
  InitMission m;
  EXPECT_FALSE(ParseInitMission("loop", &m));
}

}  // namespace
}  // namespace quadtune::app
