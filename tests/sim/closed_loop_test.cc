#include "sim/closed_loop.h"

#include <gtest/gtest.h>

#include "control/dob_dsc_controller.h"
#include "test_controllers.h"
#include "test_utils/matrices_near.h"
#include "test_utils/paper_problem.h"
#include "test_utils/tolerances.h"

namespace quadtune::sim {
namespace {

using quadtune::testing::kRoundoffTol;
using quadtune::testing::MatricesNear;

/// Records the measurement it is given; outputs a fixed command.
class RecordingController final : public control::Controller {
 public:
  [[nodiscard]] std::string_view name() const override { return "recording"; }
  [[nodiscard]] int state_size() const override { return 1; }
  [[nodiscard]] control::ControllerState InitialState(
      double, const model::RigidState& y, const scenario::ReferenceSample&) const override {
    control::ControllerState z(1);
    z << y.p[0] + 100.0;
    return z;
  }
  using control::Controller::Evaluate;
  void Evaluate(double,
                const model::RigidState& y,
                const model::AngleTrig& trig,
                const scenario::ReferenceSample&,
                const control::ControllerState& z,
                control::ControlOutput* u,
                control::ControllerState* z_dot,
                control::ControlSignals* s) const override {
    seen = y;
    seen_trig = trig;
    u->F = 7.0;
    u->tau = Eigen::Vector3d(0.1, 0.2, 0.3);
    if (z_dot != nullptr) {
      z_dot->resize(1);
      (*z_dot) << -2.0 * z[0];
    }
    if (s != nullptr) *s = control::ControlSignals{};
  }
  mutable model::RigidState seen;
  mutable model::AngleTrig seen_trig;
};

TEST(ClosedLoopTest, StateLayoutIsPlantThenController) {
  model::RigidState s;
  s.p = {1, 2, 3};
  s.p_dot = {4, 5, 6};
  s.q = {0.1, 0.2, 0.3};
  s.q_dot = {0.4, 0.5, 0.6};
  State x = State::Zero(13);
  SetPlantPart(s, &x);
  EXPECT_EQ(PlantPart(x), s);
  EXPECT_EQ(x[0], 1);
  EXPECT_EQ(x[3], 4);
  EXPECT_EQ(x[6], 0.1);
  EXPECT_EQ(x[9], 0.4);
  EXPECT_EQ(x[12], 0.0);
}

TEST(ClosedLoopTest, InitialStateAndSize) {
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const RecordingController c;
  scenario::Scenario s = quadtune::testing::PaperScenario();
  const ClosedLoop loop(a, c, s);
  EXPECT_EQ(loop.size(), 13);
  const State x = loop.InitialState();
  ASSERT_EQ(x.size(), 13);
  EXPECT_EQ(PlantPart(x), s.initial);
  EXPECT_EQ(x[12], s.initial.p[0] + 100.0);
}

TEST(ClosedLoopTest, MassScaleChangesThePlantOnly) {
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const RecordingController c;
  scenario::Scenario s;
  s.mass_scale = 1.25;
  const ClosedLoop loop(a, c, s);
  EXPECT_DOUBLE_EQ(loop.plant_airframe().m, 1.25 * a.m);
  EXPECT_EQ(loop.plant_airframe().J, a.J);
  // The plant's vertical acceleration uses the scaled mass: F / (1.25 m) - g at level attitude.
  State x = loop.InitialState(), x_dot;
  loop.Derivative(0.0, x, NoiseSample{}, &x_dot, nullptr);
  EXPECT_NEAR(x_dot[5], 7.0 / (1.25 * a.m) - a.g, kRoundoffTol);
}

TEST(ClosedLoopTest, ControllerSeesNoisyAttitudeWhileThePlantAndSampleKeepTheTruth) {
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const RecordingController c;
  scenario::Scenario s = quadtune::testing::PaperScenario();
  s.initial.q = {0.1, -0.2, 0.3};
  s.initial.q_dot = {0.5, 0.0, -0.5};
  const ClosedLoop loop(a, c, s);
  const State x = loop.InitialState();
  NoiseSample n;
  n.q = {0.01, 0.02, 0.03};
  n.q_dot = {-0.1, 0.2, -0.3};
  State x_dot;
  Sample smp;
  loop.Derivative(1.5, x, n, &x_dot, &smp);
  EXPECT_TRUE(MatricesNear(c.seen.q, s.initial.q + n.q, 0.0));
  EXPECT_TRUE(MatricesNear(c.seen.q_dot, s.initial.q_dot + n.q_dot, 0.0));
  EXPECT_TRUE(MatricesNear(c.seen.p, s.initial.p, 0.0));  // no noise on position
  EXPECT_EQ(smp.x, s.initial);                            // the sample holds the true state
  // The plant integrates the true rates.
  EXPECT_TRUE(MatricesNear(x_dot.segment<3>(6), s.initial.q_dot, 0.0));
  // The sample carries time, command, reference and true disturbances at t.
  EXPECT_EQ(smp.t, 1.5);
  EXPECT_EQ(smp.u.F, 7.0);
  EXPECT_TRUE(MatricesNear(smp.r.p, s.reference.Sample(1.5).p, 0.0));
  EXPECT_TRUE(MatricesNear(smp.d, s.d.Value(1.5), 0.0));
  EXPECT_TRUE(MatricesNear(smp.tau_d, s.tau_d.Value(1.5), 0.0));
  // And the controller's z' is the tail of x'.
  EXPECT_EQ(x_dot[12], -2.0 * x[12]);
}

TEST(ClosedLoopTest, TheSinesAndCosinesTheControllerGetsAreThoseOfTheAnglesItMeasures) {
  // Shared with the plant when there is no attitude noise; its own when there is. Exact: the
  // same libm calls on the same doubles.
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const RecordingController c;
  scenario::Scenario s = quadtune::testing::PaperScenario();
  s.initial.q = {0.1, -0.2, 0.3};
  const ClosedLoop loop(a, c, s);
  const State x = loop.InitialState();
  State x_dot;
  const model::AngleTrig truth = model::AngleTrig::Of(s.initial.q);
  loop.Derivative(0.5, x, NoiseSample{}, &x_dot, nullptr);
  EXPECT_TRUE(MatricesNear(c.seen_trig.c, truth.c, 0.0));
  EXPECT_TRUE(MatricesNear(c.seen_trig.s, truth.s, 0.0));
  NoiseSample n;
  n.q = {0.01, -0.02, 0.03};
  loop.Derivative(0.5, x, n, &x_dot, nullptr);
  const model::AngleTrig noisy = model::AngleTrig::Of(s.initial.q + n.q);
  EXPECT_TRUE(MatricesNear(c.seen_trig.c, noisy.c, 0.0));
  EXPECT_TRUE(MatricesNear(c.seen_trig.s, noisy.s, 0.0));
  // Noise on the rates only: the angles, hence the sines and cosines, are the true ones.
  n.q.setZero();
  n.q_dot = {0.1, 0.1, 0.1};
  loop.Derivative(0.5, x, n, &x_dot, nullptr);
  EXPECT_TRUE(MatricesNear(c.seen_trig.c, truth.c, 0.0));
}

TEST(ClosedLoopTest, SharedTrigonometryGivesTheSameDerivativeAsSeparateEvaluation) {
  // The DOB-DSC loop's x' against the controller and the plant evaluated on their own (each
  // computing its sines and cosines): bit for bit, with and without attitude noise.
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const control::DobDscController c(control::DobDscGains::HaPark2022(), a);
  scenario::Scenario s = quadtune::testing::PaperScenario();
  s.initial.q = {0.1, -0.2, 0.3};
  s.initial.q_dot = {0.5, 0.4, -0.5};
  const ClosedLoop loop(a, c, s);
  const State x = loop.InitialState();
  for (const Eigen::Vector3d& nq : {Eigen::Vector3d::Zero().eval(), Eigen::Vector3d(0.01, 0.0, -0.02)}) {
    NoiseSample n;
    n.q = nq;
    State x_dot;
    loop.Derivative(1.25, x, n, &x_dot, nullptr);
    const Exogenous e = loop.ExogenousAt(1.25);
    model::RigidState y = s.initial;
    y.q += n.q;
    control::ControlOutput u;
    control::ControllerState z_dot;
    c.Evaluate(1.25, y, e.r, x.tail(11), &u, &z_dot, nullptr);
    Eigen::Vector3d p_ddot, q_ddot;
    model::PlantAccelerations(a, s.initial, u.F, u.tau, e.d, e.tau_d, &p_ddot, &q_ddot);
    EXPECT_TRUE(MatricesNear(x_dot.segment<3>(3), p_ddot, 0.0));
    EXPECT_TRUE(MatricesNear(x_dot.segment<3>(9), q_ddot, 0.0));
    EXPECT_TRUE(MatricesNear(x_dot.tail(11), z_dot, 0.0));
  }
}

TEST(ClosedLoopTest, PlantDerivativeIsThePlantOfEquations1And2) {
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const RecordingController c;
  scenario::Scenario s = quadtune::testing::PaperScenario();
  s.initial.q = {0.1, -0.2, 0.3};
  s.initial.p_dot = {1.0, 2.0, 3.0};
  s.initial.q_dot = {0.5, 0.4, -0.5};
  const ClosedLoop loop(a, c, s);
  const State x = loop.InitialState();
  control::ControlOutput u{.F = 50.0, .tau = Eigen::Vector3d(0.1, -0.1, 0.05)};
  State x_dot = State::Zero(13);
  loop.PlantDerivative(2.0, x, u, &x_dot);
  Eigen::Vector3d p_ddot, q_ddot;
  model::PlantAccelerations(
      a, s.initial, u.F, u.tau, s.d.Value(2.0), s.tau_d.Value(2.0), &p_ddot, &q_ddot);
  EXPECT_TRUE(MatricesNear(x_dot.segment<3>(0), s.initial.p_dot, 0.0));
  EXPECT_TRUE(MatricesNear(x_dot.segment<3>(3), p_ddot, 0.0));
  EXPECT_TRUE(MatricesNear(x_dot.segment<3>(6), s.initial.q_dot, 0.0));
  EXPECT_TRUE(MatricesNear(x_dot.segment<3>(9), q_ddot, 0.0));
}

}  // namespace
}  // namespace quadtune::sim
