#include "control/dob_dsc_controller.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "model/plant.h"
#include "sim/closed_loop.h"
#include "test_utils/matrices_near.h"
#include "test_utils/paper_problem.h"
#include "test_utils/tolerances.h"

namespace quadtune::control {
namespace {

using quadtune::testing::kEquilibriumTol;
using quadtune::testing::kIdentityTol;
using quadtune::testing::kRoundoffTol;
using quadtune::testing::MatricesNear;
using V3 = Eigen::Vector3d;

model::RigidState SomeState() {
  model::RigidState y;
  y.p = {0.3, -2.0, 1.5};
  y.p_dot = {0.4, -0.1, 0.25};
  y.q = {0.2, -0.3, 0.9};
  y.q_dot = {0.5, -0.2, 0.1};
  return y;
}

TEST(DobDscGainsTest, PaperGainsAreSection4) {
  const DobDscGains k = DobDscGains::HaPark2022();
  EXPECT_TRUE(MatricesNear(k.K1, V3::Constant(3.0), 0.0));
  EXPECT_TRUE(MatricesNear(k.K2, V3::Constant(5.0), 0.0));
  EXPECT_TRUE(MatricesNear(k.K3, V3::Constant(5.0), 0.0));
  EXPECT_TRUE(MatricesNear(k.L1, V3::Constant(10.0), 0.0));
  EXPECT_TRUE(MatricesNear(k.L2, V3::Constant(10.0), 0.0));
  EXPECT_TRUE(MatricesNear(k.Gamma_p, V3::Ones(), 0.0));
  EXPECT_TRUE(MatricesNear(k.Gamma1, Eigen::Vector2d::Constant(0.01), 0.0));
  EXPECT_TRUE(MatricesNear(k.Gamma2, V3::Constant(0.01), 0.0));
  EXPECT_EQ(k.eps2, 0.5);
  EXPECT_TRUE(k.Validate().empty());
}

TEST(DobDscGainsTest, ValidateNamesEachBadEntry) {
  DobDscGains k;
  k.K2[1] = -1.0;
  k.Gamma1[0] = std::numeric_limits<double>::quiet_NaN();
  k.L2[2] = 0.0;
  k.eps2 = 0.0;
  const auto errors = k.Validate("controller.gains.");
  std::vector<std::string> keys;
  for (const auto& e : errors) keys.push_back(e.key_path);
  EXPECT_THAT(keys,
              ::testing::UnorderedElementsAre("controller.gains.K2[1]",
                                              "controller.gains.L2[2]",
                                              "controller.gains.Gamma1[0]",
                                              "controller.gains.eps2"));
}

TEST(DobDscGainsTest, ValidateShowsASmallBadValueAsItIs) {
  // std::to_string printed -1e-7 as "-0.000000", which reads as a zero that is not there.
  DobDscGains k;
  k.Gamma1[1] = -1e-7;
  const auto errors = k.Validate("controller.gains.");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].message.find("got -1e-07"), std::string::npos) << errors[0].message;
  EXPECT_EQ(errors[0].message.find("0.000000"), std::string::npos) << errors[0].message;
}

TEST(DobDscControllerTest, DescribesItself) {
  const DobDscController c(DobDscGains::HaPark2022(), quadtune::testing::PaperAirframe());
  EXPECT_EQ(c.name(), "dob_dsc");
  EXPECT_EQ(c.state_size(), 11);
  EXPECT_LE(c.state_size(), kMaxControllerStates);
}

TEST(DobDscControllerTest, InitialStateStartsFiltersOnTheirInputsAndObserversAtZero) {
  const DobDscController c(DobDscGains::HaPark2022(), quadtune::testing::PaperAirframe());
  const scenario::Reference ref = scenario::Reference::HaPark2022();
  for (double t : {0.0, 3.7}) {
    const scenario::ReferenceSample r = ref.Sample(t);
    const model::RigidState y = SomeState();
    const ControllerState z = c.InitialState(t, y, r);
    ASSERT_EQ(z.size(), 11);
    const DobDscTerms<double> o = c.Terms(y, r, z);
    // Same inputs, same arithmetic: these are exact.
    EXPECT_TRUE(MatricesNear(o.w1, Eigen::Vector2d::Zero(), 0.0));
    EXPECT_TRUE(MatricesNear(o.w2, V3::Zero(), 0.0));
    EXPECT_TRUE(MatricesNear(o.d_hat, V3::Zero(), 0.0));
    EXPECT_TRUE(MatricesNear(o.tau_hat, V3::Zero(), 0.0));
    // So the filters start at rest.
    EXPECT_TRUE(MatricesNear(o.alphabar1_dot, Eigen::Vector2d::Zero(), 0.0));
    EXPECT_TRUE(MatricesNear(o.alphabar2_dot, V3::Zero(), 0.0));
  }
}

TEST(DobDscControllerTest, EvaluateReportsTheTermsOfTheLaw) {
  const DobDscController c(DobDscGains::HaPark2022(), quadtune::testing::PaperAirframe());
  const scenario::ReferenceSample r = scenario::Reference::HaPark2022().Sample(2.0);
  const model::RigidState y = SomeState();
  ControllerState z = c.InitialState(2.0, y, r);
  z += ControllerState::LinSpaced(11, -0.3, 0.4);  // away from the filter equilibrium
  const DobDscTerms<double> o = c.Terms(y, r, z);
  ControlOutput u;
  ControllerState z_dot;
  ControlSignals sig;
  c.Evaluate(2.0, y, r, z, &u, &z_dot, &sig);
  EXPECT_EQ(u.F, o.F);
  EXPECT_TRUE(MatricesNear(u.tau, o.tau, 0.0));
  ASSERT_EQ(z_dot.size(), 11);
  EXPECT_TRUE(MatricesNear(z_dot.segment<2>(0), o.alphabar1_dot, 0.0));
  EXPECT_TRUE(MatricesNear(z_dot.segment<3>(2), o.alphabar2_dot, 0.0));
  EXPECT_TRUE(MatricesNear(z_dot.segment<3>(5), o.rho1_dot, 0.0));
  EXPECT_TRUE(MatricesNear(z_dot.segment<3>(8), o.rho2_dot, 0.0));
  EXPECT_TRUE(MatricesNear(sig.d_hat, o.d_hat, 0.0));
  EXPECT_TRUE(MatricesNear(sig.tau_hat, o.tau_hat, 0.0));
  // Desired angles: alphabar_1 are the desired tan(phi), tan(theta) (Remark 3).
  EXPECT_TRUE(MatricesNear(sig.q_d, V3(std::atan(z[0]), std::atan(z[1]), r.psi), kIdentityTol));
  // The state layout of the header: [alphabar_1, alphabar_2, rho_1, rho_2].
  EXPECT_TRUE(MatricesNear(o.alphabar1, z.segment<2>(0), 0.0));
  EXPECT_TRUE(MatricesNear(o.alphabar2, z.segment<3>(2), 0.0));
  EXPECT_TRUE(MatricesNear(o.d_hat, z.segment<3>(5) + 10.0 * y.p_dot, kIdentityTol));
  EXPECT_TRUE(MatricesNear(o.tau_hat, z.segment<3>(8) + 10.0 * y.q_dot, kIdentityTol));
  // Null outputs are allowed.
  ControlOutput u2;
  c.Evaluate(2.0, y, r, z, &u2, nullptr, nullptr);
  EXPECT_EQ(u2.F, u.F);
}

TEST(DobDscControllerTest, ZetaIsEps2ExactlyWhenEps1IsZero) {
  // At the setpoint with zero velocity: e13 = 0, f13 = -g, so eps_1 = g - dhat_3 = g - rho_1,3;
  // choosing rho_1,3 = g makes eps_1 exactly 0.
  const DobDscGains k = DobDscGains::HaPark2022();
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const DobDscController c(k, a);
  const scenario::ReferenceSample r =
      scenario::Reference::Setpoint(V3(1.0, 2.0, 3.0), 0.3).Sample(0.0);
  model::RigidState y;
  y.p = r.p;
  y.q = {0.1, -0.2, 0.3};
  ControllerState z = ControllerState::Zero(11);
  z[7] = a.g;
  const DobDscTerms<double> o = c.Terms(y, r, z);
  ASSERT_EQ(o.eps1, 0.0);
  EXPECT_EQ(o.zeta, k.eps2);
  EXPECT_NEAR(o.F, a.m * k.eps2 / (std::cos(0.1) * std::cos(-0.2)), kIdentityTol);
  EXPECT_TRUE(std::isfinite(o.alpha1[0]) && std::isfinite(o.alpha1[1]));
  // Just off zero, zeta follows eps_1 again (no eps2 blending).
  z[7] = a.g + 1e-3;
  const DobDscTerms<double> o2 = c.Terms(y, r, z);
  EXPECT_NEAR(o2.eps1, -1e-3, kRoundoffTol);
  EXPECT_EQ(o2.zeta, o2.eps1);
}

TEST(DobDscControllerTest, HoverAtTheSetpointIsAnEquilibriumOfTheClosedLoop) {
  const DobDscGains k = DobDscGains::HaPark2022();
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const DobDscController c(k, a);
  for (const double yaw : {0.0, std::numbers::pi / 4, -2.0}) {
    scenario::Scenario s;
    s.reference = scenario::Reference::Setpoint(V3(1.0, -2.0, 3.0), yaw);
    s.initial.p = V3(1.0, -2.0, 3.0);
    s.initial.q = V3(0.0, 0.0, yaw);
    const sim::ClosedLoop loop(a, c, s);
    const sim::State x = loop.InitialState();
    for (const double t : {0.0, 5.0}) {
      sim::State x_dot;
      sim::Sample sample;
      loop.Derivative(t, x, sim::NoiseSample{}, &x_dot, &sample);
      ASSERT_EQ(x_dot.size(), 23);
      EXPECT_TRUE(MatricesNear(x_dot, sim::State::Zero(23), kEquilibriumTol)) << "yaw " << yaw;
      EXPECT_NEAR(sample.u.F, a.m * a.g, kEquilibriumTol * a.m);
      EXPECT_TRUE(MatricesNear(sample.u.tau, V3::Zero(), kEquilibriumTol));
    }
  }
}

TEST(DobDscControllerTest, ObserversEstimateAConstantDisturbanceExactlyAtEquilibrium) {
  // Hovering at the setpoint against a constant vertical d and any constant tau_d, with the
  // observers already converged (dhat = d, tauhat = tau_d): by hand, eps_1 = g - d_3, so
  // F = m (g - d_3) and tau = -J tau_d cancel the disturbances, and the loop is again at rest.
  const DobDscGains k = DobDscGains::HaPark2022();
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const DobDscController c(k, a);
  const double yaw = 0.0;
  const V3 d(0.0, 0.0, 1.5), tau_d(0.3, -0.2, 0.1);  // vertical d: the equilibrium stays level
  scenario::Scenario s;
  s.reference = scenario::Reference::Setpoint(V3::Zero(), yaw);
  for (int i = 0; i < 3; ++i) {
    s.d.axes[i].offset = d[i];
    s.tau_d.axes[i].offset = tau_d[i];
  }
  const sim::ClosedLoop loop(a, c, s);
  sim::State x = loop.InitialState();
  // rho such that dhat = d, tauhat = tau_d at zero velocity.
  x.segment<3>(12 + 5) = d;
  x.segment<3>(12 + 8) = tau_d;
  // Filters on their inputs at this state.
  const model::RigidState y = sim::PlantPart(x);
  const scenario::ReferenceSample r = s.reference.Sample(0.0);
  ControllerState z = x.tail(11);
  z.segment<2>(0) = c.Terms(y, r, z).alpha1;
  z.segment<3>(2) = c.Terms(y, r, z).alpha2;
  x.tail(11) = z;
  sim::State x_dot;
  sim::Sample sample;
  loop.Derivative(0.0, x, sim::NoiseSample{}, &x_dot, &sample);
  EXPECT_TRUE(MatricesNear(x_dot, sim::State::Zero(23), kEquilibriumTol));
  EXPECT_NEAR(sample.u.F, a.m * (a.g - d[2]), kEquilibriumTol * a.m);
  EXPECT_TRUE(MatricesNear(sample.u.tau, -a.J.cwiseProduct(tau_d), kEquilibriumTol));
}

}  // namespace
}  // namespace quadtune::control
