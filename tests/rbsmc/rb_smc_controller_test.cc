// RB-SMC's own predictions (src/control/rb_smc_controller.h): the sliding identity of the inner loop, the
// designed error dynamics of the outer loop, the steady error a constant force disturbance
// leaves with and without the switching term, and the paper scenario with the starting gains.
#include "control/rb_smc_controller.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>

#include "common/random.h"
#include "cost/run.h"
#include "model/plant.h"
#include "sim/closed_loop.h"
#include "sim/simulate.h"
#include "test_utils/dual.h"
#include "test_utils/matrices_near.h"
#include "test_utils/paper_problem.h"
#include "test_utils/tolerances.h"

// The elementary functions the law uses beyond those of test_utils/dual.h, for forward mode.
// Found by argument-dependent lookup from inside ComputeRbSmcTerms<Dual>.
namespace quadtune::testing {
inline Dual tanh(const Dual& a) {
  const double t = std::tanh(a.v);
  return {t, (1.0 - t * t) * a.d};
}
inline Dual asin(const Dual& a) { return {std::asin(a.v), a.d / std::sqrt(1.0 - a.v * a.v)}; }
inline Dual atan2(const Dual& y, const Dual& x) {
  return {std::atan2(y.v, x.v), (x.v * y.d - y.v * x.d) / (x.v * x.v + y.v * y.v)};
}
}  // namespace quadtune::testing

namespace quadtune::control {
namespace {

using quadtune::testing::Derivs;
using quadtune::testing::Dual;
using quadtune::testing::kIdentityTol;
using quadtune::testing::MakeDual;
using quadtune::testing::MatricesNear;
using quadtune::testing::Values;
using V3 = Eigen::Vector3d;
using D3 = Eigen::Matrix<Dual, 3, 1>;

double Uniform(std::uint64_t i, double lo, double hi) {
  return lo + (hi - lo) * UniformOpen(Mix64(SplitSeed(77, i)));
}

RbSmcGains WithOptions(RbSmcSwitching sw, RbSmcThrustInversion inv, RbSmcAttitudeDerivatives der) {
  RbSmcGains g = RbSmcGains::StartingGains();
  g.options = {.switching = sw, .thrust_inversion = inv, .attitude_derivatives = der};
  return g;
}

// ---------------------------------------------------------------------------------------------
// Gains, options, signals

TEST(RbSmcGainsTest, StartingGainsAreValidAndTheOptionsThePapers) {
  const RbSmcGains g = RbSmcGains::StartingGains();
  EXPECT_TRUE(g.Validate().empty());
  EXPECT_EQ(g.options.switching, RbSmcSwitching::kTanh);  // "tanh in place of sgn"
  EXPECT_EQ(g.options.thrust_inversion, RbSmcThrustInversion::kAttitudeCoupled);
  EXPECT_EQ(g.options.attitude_derivatives, RbSmcAttitudeDerivatives::kFilter);
  // Robust by construction for the paper's disturbances (rbsmc.md): eta_j > |d_j| and
  // eps_i > |tau_d,i| = [7.04, 6.83, 4.19] rad/s^2.
  const V3 d(2.5, 1.25, 2.0), tau_d(7.04, 6.83, 4.19);
  EXPECT_TRUE((g.eta.array() > d.array()).all());
  EXPECT_TRUE((g.eps.array() > tau_d.array()).all());
}

TEST(RbSmcGainsTest, ValidateNamesEachBadEntry) {
  RbSmcGains g;
  g.l1[0] = 0.0;                                      // must be > 0
  g.eta[1] = -0.1;                                    // may be 0, not negative
  g.c[2] = std::numeric_limits<double>::quiet_NaN();  // must be finite
  g.eps[0] = 0.0;                                     // allowed
  g.delta_a = -1.0;
  g.omega_n = std::numeric_limits<double>::infinity();
  const auto errors = g.Validate("controller.gains.");
  std::vector<std::string> keys;
  for (const auto& e : errors) keys.push_back(e.key_path);
  EXPECT_THAT(keys,
              ::testing::UnorderedElementsAre("controller.gains.l1[0]",
                                              "controller.gains.eta[1]",
                                              "controller.gains.c[2]",
                                              "controller.gains.delta_a",
                                              "controller.gains.omega_n"));
}

TEST(RbSmcGainsTest, ValidateShowsASmallBadValueAsItIs) {
  RbSmcGains g;
  g.eta[0] = -2.5e-8;  // std::to_string printed "-0.000000"
  const auto errors = g.Validate("controller.gains.");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].message.find("got -2.5e-08"), std::string::npos) << errors[0].message;
}

TEST(RbSmcOptionsTest, SpellingsRoundTripAndUnknownOnesAreRejected) {
  for (auto v : {RbSmcSwitching::kTanh, RbSmcSwitching::kSgn}) {
    RbSmcSwitching w = v == RbSmcSwitching::kTanh ? RbSmcSwitching::kSgn : RbSmcSwitching::kTanh;
    ASSERT_TRUE(ParseRbSmcOption(ToString(v), &w));
    EXPECT_EQ(w, v);
  }
  for (auto v : {RbSmcThrustInversion::kAttitudeCoupled, RbSmcThrustInversion::kExact}) {
    RbSmcThrustInversion w = v == RbSmcThrustInversion::kExact
                                 ? RbSmcThrustInversion::kAttitudeCoupled
                                 : RbSmcThrustInversion::kExact;
    ASSERT_TRUE(ParseRbSmcOption(ToString(v), &w));
    EXPECT_EQ(w, v);
  }
  for (auto v : {RbSmcAttitudeDerivatives::kFilter, RbSmcAttitudeDerivatives::kZero}) {
    RbSmcAttitudeDerivatives w = v == RbSmcAttitudeDerivatives::kZero
                                     ? RbSmcAttitudeDerivatives::kFilter
                                     : RbSmcAttitudeDerivatives::kZero;
    ASSERT_TRUE(ParseRbSmcOption(ToString(v), &w));
    EXPECT_EQ(w, v);
  }
  EXPECT_EQ(ToString(RbSmcSwitching::kSgn), "sgn");
  EXPECT_EQ(ToString(RbSmcThrustInversion::kAttitudeCoupled), "attitude_coupled");
  EXPECT_EQ(ToString(RbSmcAttitudeDerivatives::kZero), "zero");
  RbSmcSwitching sw = RbSmcSwitching::kTanh;
  EXPECT_FALSE(ParseRbSmcOption("sign", &sw));
  EXPECT_EQ(sw, RbSmcSwitching::kTanh);  // untouched
  RbSmcThrustInversion inv = RbSmcThrustInversion::kExact;
  EXPECT_FALSE(ParseRbSmcOption("Exact", &inv));
  RbSmcAttitudeDerivatives der = RbSmcAttitudeDerivatives::kZero;
  EXPECT_FALSE(ParseRbSmcOption("", &der));
}

model::RigidState SomeState() {
  model::RigidState y;
  y.p = {0.3, -2.0, 1.5};
  y.p_dot = {0.4, -0.1, 0.25};
  y.q = {0.2, -0.3, 0.9};
  y.q_dot = {0.5, -0.2, 0.1};
  return y;
}

TEST(RbSmcControllerTest, InitialStatePutsTheFilterOnItsInputAtRest) {
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const scenario::Reference ref = scenario::Reference::HaPark2022();
  for (auto inv : {RbSmcThrustInversion::kAttitudeCoupled, RbSmcThrustInversion::kExact}) {
    const RbSmcController c(
        WithOptions(RbSmcSwitching::kTanh, inv, RbSmcAttitudeDerivatives::kFilter), a);
    for (double t : {0.0, 3.7}) {
      const scenario::ReferenceSample r = ref.Sample(t);
      const model::RigidState y = SomeState();
      const ControllerState z = c.InitialState(t, y, r);
      ASSERT_EQ(z.size(), 4);
      const RbSmcTerms<double> o = c.Terms(y, r, z);
      // Same inputs, same arithmetic: exact.
      EXPECT_TRUE(MatricesNear(o.q_f, o.q_cmd, 0.0));
      EXPECT_TRUE(MatricesNear(o.q_f_dot, Eigen::Vector2d::Zero(), 0.0));
      EXPECT_TRUE(MatricesNear(o.q_f_ddot, Eigen::Vector2d::Zero(), 0.0));
    }
  }
}

TEST(RbSmcControllerTest, EvaluateReportsTheTermsAndNoObserverEstimates) {
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const scenario::ReferenceSample r = scenario::Reference::HaPark2022().Sample(2.0);
  const model::RigidState y = SomeState();
  for (auto der : {RbSmcAttitudeDerivatives::kFilter, RbSmcAttitudeDerivatives::kZero}) {
    const RbSmcController c(
        WithOptions(RbSmcSwitching::kTanh, RbSmcThrustInversion::kAttitudeCoupled, der), a);
    ControllerState z = c.InitialState(2.0, y, r);
    z += ControllerState::LinSpaced(4, -0.3, 0.4);  // filter off its input
    const RbSmcTerms<double> o = c.Terms(y, r, z);
    ControlOutput u;
    ControllerState z_dot;
    ControlSignals sig;
    sig.d_hat.setConstant(1.0);  // must be overwritten with zeros
    sig.tau_hat.setConstant(1.0);
    c.Evaluate(2.0, y, r, z, &u, &z_dot, &sig);
    EXPECT_EQ(u.F, o.F);
    EXPECT_TRUE(MatricesNear(u.tau, o.tau, 0.0));
    ASSERT_EQ(z_dot.size(), 4);
    // The layout of the header: z = [phi_f, theta_f, phi_f', theta_f'], whatever the option.
    EXPECT_TRUE(MatricesNear(o.q_f, z.head<2>(), 0.0));
    EXPECT_TRUE(MatricesNear(z_dot.head<2>(), z.tail<2>(), 0.0));
    EXPECT_TRUE(MatricesNear(z_dot.tail<2>(), o.q_f_ddot, 0.0));
    // RB-SMC has no observer.
    EXPECT_TRUE(MatricesNear(sig.d_hat, V3::Zero(), 0.0));
    EXPECT_TRUE(MatricesNear(sig.tau_hat, V3::Zero(), 0.0));
    // q_d is what the inner loop tracks.
    const Eigen::Vector2d tracked = der == RbSmcAttitudeDerivatives::kFilter ? o.q_f : o.q_cmd;
    EXPECT_TRUE(MatricesNear(sig.q_d, V3(tracked[0], tracked[1], r.psi), 0.0));
    EXPECT_TRUE(MatricesNear(o.q_d, sig.q_d, 0.0));
    if (der == RbSmcAttitudeDerivatives::kZero) {
      EXPECT_TRUE(MatricesNear(o.q_d_dot, V3(0.0, 0.0, r.psi_dot), 0.0));
      EXPECT_TRUE(MatricesNear(o.q_d_ddot, V3(0.0, 0.0, r.psi_ddot), 0.0));
    }
  }
}

TEST(RbSmcControllerTest, InversionsAgreeWhereTheyShouldAndFollowTheirFormulas) {
  // Hand evaluation of rbsmc.md's thrust and attitude formulas at one state.
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const scenario::ReferenceSample r = scenario::Reference::HaPark2022().Sample(1.3);
  const model::RigidState y = SomeState();
  const RbSmcController coupled(WithOptions(RbSmcSwitching::kTanh,
                                            RbSmcThrustInversion::kAttitudeCoupled,
                                            RbSmcAttitudeDerivatives::kFilter),
                                a);
  const RbSmcController exact(
      WithOptions(
          RbSmcSwitching::kTanh, RbSmcThrustInversion::kExact, RbSmcAttitudeDerivatives::kFilter),
      a);
  const ControllerState z = ControllerState::Zero(4);
  const RbSmcTerms<double> oc = coupled.Terms(y, r, z), oe = exact.Terms(y, r, z);
  // The outer loop does not depend on the inversion.
  EXPECT_TRUE(MatricesNear(oc.v, oe.v, 0.0));
  const V3 v = oc.v;
  const double cp = std::cos(r.psi), sp = std::sin(r.psi), w = v[2] + a.g;
  const double tol = kIdentityTol;
  EXPECT_NEAR(oc.F, a.m * w / (std::cos(y.q[0]) * std::cos(y.q[1])), tol * std::abs(oc.F));
  EXPECT_NEAR(oe.F, a.m * std::sqrt(v[0] * v[0] + v[1] * v[1] + w * w), tol * std::abs(oe.F));
  const double ux = a.m * v[0] / oc.F, uy = a.m * v[1] / oc.F;
  const double phi_c = std::asin(std::clamp(ux * sp - uy * cp, -1.0, 1.0));
  EXPECT_NEAR(oc.q_cmd[0], phi_c, tol);
  EXPECT_NEAR(
      oc.q_cmd[1], std::asin(std::clamp((ux * cp + uy * sp) / std::cos(phi_c), -1.0, 1.0)), tol);
  EXPECT_NEAR(oe.q_cmd[0], std::asin(a.m * (v[0] * sp - v[1] * cp) / oe.F), tol);
  EXPECT_NEAR(oe.q_cmd[1], std::atan2(v[0] * cp + v[1] * sp, w), tol);
  // The exact inversion reproduces the commanded acceleration when the attitude is its own:
  // R(q_d) F/m - G = v (the defining property of a thrust-vector inversion).
  const V3 q_d(oe.q_cmd[0], oe.q_cmd[1], r.psi);
  const V3 acc = model::ThrustDirection<double>(q_d) * (oe.F / a.m) - V3(0.0, 0.0, a.g);
  EXPECT_TRUE(MatricesNear(acc, v, kIdentityTol * (1.0 + v.norm())));
}

// ---------------------------------------------------------------------------------------------
// Identities along the flow, by forward mode: every input carries its time derivative (the
// plant's p'', q'' from model::PlantAccelerations with the controller's command, the filter's z'
// from Evaluate, the reference's analytic derivatives), so `.d` of any term is its exact rate.

/// The paper's position reference with a yaw that moves (psi_r', psi_r'' != 0), so that the
/// identities also check the yaw channel's feedforward.
const scenario::Reference& YawingReference() {
  static const scenario::Reference ref(
      scenario::Reference::HaPark2022().position(),
      scenario::SinusoidSignal{.offset = 0.3, .terms = {{0.8, 1.3, 0.2}}},
      "sinusoids");
  return ref;
}

struct FlowPoint {
  model::RigidState y;
  V3 p_ddot, q_ddot;
  scenario::ReferenceSample r;
  ControllerState z, z_dot;
  V3 d, tau_d;
  ControlOutput u;
};

FlowPoint MakeFlowPoint(const RbSmcController& c,
                        const model::RigidState& y,
                        double t,
                        const ControllerState& z,
                        const V3& d,
                        const V3& tau_d) {
  FlowPoint f;
  f.y = y;
  f.r = YawingReference().Sample(t);
  f.z = z;
  f.d = d;
  f.tau_d = tau_d;
  c.Evaluate(t, y, f.r, z, &f.u, &f.z_dot, nullptr);
  model::PlantAccelerations(c.airframe(), y, f.u.F, f.u.tau, d, tau_d, &f.p_ddot, &f.q_ddot);
  return f;
}

RbSmcTerms<Dual> DualTerms(const RbSmcController& c, const FlowPoint& f) {
  scenario::ReferenceSampleT<Dual> rd;
  rd.p = MakeDual<3>(f.r.p, f.r.v);
  rd.v = MakeDual<3>(f.r.v, f.r.a);
  rd.a = MakeDual<3>(f.r.a, f.r.j);
  rd.j = MakeDual<3>(f.r.j, V3::Zero());  // not used by the law
  rd.psi = Dual(f.r.psi, f.r.psi_dot);
  rd.psi_dot = Dual(f.r.psi_dot, f.r.psi_ddot);
  rd.psi_ddot = Dual(f.r.psi_ddot, f.r.psi_dddot);
  rd.psi_dddot = Dual(f.r.psi_dddot, 0.0);
  const Eigen::Vector4d z4 = f.z.head<4>(), zd4 = f.z_dot.head<4>();
  return ComputeRbSmcTerms<Dual>(c.gains(),
                                 c.airframe(),
                                 MakeDual<3>(f.y.p, f.y.p_dot),
                                 MakeDual<3>(f.y.p_dot, f.p_ddot),
                                 MakeDual<3>(f.y.q, f.y.q_dot),
                                 MakeDual<3>(f.y.q_dot, f.q_ddot),
                                 rd,
                                 MakeDual<4>(z4, zd4));
}

model::RigidState RandomState(std::uint64_t* n) {
  auto u = [&](double lo, double hi) { return Uniform((*n)++, lo, hi); };
  model::RigidState y;
  y.p = V3(u(-6, 6), u(-6, 6), u(-6, 6));
  y.p_dot = V3(u(-3, 3), u(-3, 3), u(-3, 3));
  y.q = V3(u(-1.2, 1.2), u(-1.2, 1.2), u(-3, 3));
  y.q_dot = V3(u(-3, 3), u(-3, 3), u(-3, 3));
  return y;
}

TEST(RbSmcIdentitiesTest, InnerLoopSlidingVariableObeysTheDesignedDynamics) {
  // rbsmc.md: tau = J (q_d'' + c e' + eps sw(s) + k s) - C(q') gives
  //   s' = -eps sw(s) - k s - tau_d
  // exactly where q_d' and q_d'' are the true rates of q_d: all three angles with the filter,
  // psi only with attitude_derivatives = zero (phi_d, theta_d move but are given zero rates; psi_r
  // keeps its analytic ones). Random states, filter off its input, random tau_d and d, a moving
  // yaw reference. Tolerance: kIdentityTol relative to the largest term (|q''| reaches ~1e3
  // rad/s^2 here).
  const model::Airframe a = quadtune::testing::PaperAirframe();
  std::uint64_t n = 0;
  for (auto sw : {RbSmcSwitching::kTanh, RbSmcSwitching::kSgn}) {
    for (auto inv : {RbSmcThrustInversion::kAttitudeCoupled, RbSmcThrustInversion::kExact}) {
      for (auto der : {RbSmcAttitudeDerivatives::kFilter, RbSmcAttitudeDerivatives::kZero}) {
        const RbSmcController c(WithOptions(sw, inv, der), a);
        const RbSmcGains& g = c.gains();
        const int first = der == RbSmcAttitudeDerivatives::kFilter ? 0 : 2;
        for (int trial = 0; trial < 200; ++trial) {
          const double t = Uniform(n++, 0.0, 60.0);
          const model::RigidState y = RandomState(&n);
          ControllerState z = c.InitialState(t, y, YawingReference().Sample(t));
          for (int i = 0; i < 4; ++i) z[i] += Uniform(n++, -0.4, 0.4);
          const V3 tau_d(Uniform(n, -8, 8), Uniform(n + 1, -8, 8), Uniform(n + 2, -8, 8));
          const V3 d(Uniform(n + 3, -3, 3), Uniform(n + 4, -3, 3), Uniform(n + 5, -3, 3));
          n += 6;
          const FlowPoint f = MakeFlowPoint(c, y, t, z, d, tau_d);
          const RbSmcTerms<Dual> o = DualTerms(c, f);
          const V3 s = Values(o.s), s_dot = Derivs(o.s), sw_s = Values(o.sw_a);
          const V3 expected = -g.eps.cwiseProduct(sw_s) - g.k.cwiseProduct(s) - tau_d;
          const double scale =
              1.0 + f.q_ddot.cwiseAbs().maxCoeff() + expected.cwiseAbs().maxCoeff();
          ASSERT_TRUE(
              MatricesNear(s_dot.tail(3 - first), expected.tail(3 - first), kIdentityTol * scale))
              << ToString(sw) << ", " << ToString(inv) << ", " << ToString(der) << ", trial "
              << trial;
          // The double and dual evaluations are the same law.
          ASSERT_TRUE(MatricesNear(Values(o.tau), f.u.tau, 0.0));
        }
      }
    }
  }
}

TEST(RbSmcIdentitiesTest, OuterLoopErrorsObeyTheBacksteppingDynamics) {
  // rbsmc.md: z1' = -l1 z1 - z2 (kinematics) and, where the plant's acceleration is v + d,
  //   z2' = z1 - l2 z2 - eta sw(z2) + d.
  // Where is it v + d? p'' = R(q) F/m + d - G.
  //  - attitude_coupled: F = m (v_z + g)/(c_phi c_theta) with the measured attitude, so the z
  //    axis gets exactly v_z + d_z at EVERY attitude; x and y only when q = q_d.
  //  - exact: R(q_d) F/m - G = v, so all three axes once q = (q_cmd, psi_r).
  // This is where "the z axis differs": checked at random states, then at q = q_cmd.
  const model::Airframe a = quadtune::testing::PaperAirframe();
  std::uint64_t n = 100000;
  for (auto sw : {RbSmcSwitching::kTanh, RbSmcSwitching::kSgn}) {
    for (auto inv : {RbSmcThrustInversion::kAttitudeCoupled, RbSmcThrustInversion::kExact}) {
      const RbSmcController c(WithOptions(sw, inv, RbSmcAttitudeDerivatives::kFilter), a);
      const RbSmcGains& g = c.gains();
      int xy_mismatches = 0;
      for (int trial = 0; trial < 200; ++trial) {
        const double t = Uniform(n++, 0.0, 60.0);
        model::RigidState y = RandomState(&n);
        const V3 d(Uniform(n, -3, 3), Uniform(n + 1, -3, 3), Uniform(n + 2, -3, 3));
        n += 3;
        const bool at_q_d = trial % 2 == 1;
        if (at_q_d && inv == RbSmcThrustInversion::kExact) {
          // q_cmd of the exact inversion does not depend on q: one pass puts q on it.
          const RbSmcTerms<double> o0 =
              c.Terms(y, YawingReference().Sample(t), ControllerState::Zero(4));
          y.q = V3(o0.q_cmd[0], o0.q_cmd[1], YawingReference().Sample(t).psi);
        }
        const ControllerState z = c.InitialState(t, y, YawingReference().Sample(t));
        const FlowPoint f = MakeFlowPoint(c, y, t, z, d, V3::Zero());
        const RbSmcTerms<Dual> o = DualTerms(c, f);
        const V3 z1 = Values(o.z1), z2 = Values(o.z2), sw2 = Values(o.sw_p);
        const V3 designed = z1 - g.l2.cwiseProduct(z2) - g.eta.cwiseProduct(sw2) + d;
        const double scale = 1.0 + f.p_ddot.norm() + designed.cwiseAbs().maxCoeff();
        ASSERT_TRUE(MatricesNear(Derivs(o.z1), -g.l1.cwiseProduct(z1) - z2, kIdentityTol * scale));
        const V3 z2_dot = Derivs(o.z2);
        if (inv == RbSmcThrustInversion::kAttitudeCoupled) {
          ASSERT_NEAR(z2_dot[2], designed[2], kIdentityTol * scale) << "trial " << trial;
          // Off q_d, x and y are not the designed dynamics (the asin clamp aside, generically).
          if ((z2_dot.head<2>() - designed.head<2>()).norm() > 1e-3) ++xy_mismatches;
        } else if (at_q_d) {
          ASSERT_TRUE(MatricesNear(z2_dot, designed, kIdentityTol * scale)) << "trial " << trial;
        }
      }
      if (inv == RbSmcThrustInversion::kAttitudeCoupled) {
        EXPECT_GT(xy_mismatches, 150) << "x, y should follow the design only at q = q_d";
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// A constant force disturbance on a setpoint.
//
// In the steady state of the closed loop with constant d and tau_d = 0: the filter rests on its
// input, the inner loop has s' = -eps sw(s) - k s with no disturbance so s = 0 and e = 0, i.e.
// q = q_d exactly. With q = q_d both inversions give p'' = v + d exactly (see the identity test
// above; for attitude_coupled, R(q_d) F/m = [u_x, u_y, c_phi c_theta] F/m = [v_x, v_y, v_z + g]),
// whatever the tilt: no small-angle approximation enters. So the outer loop is exactly
//   z1' = -l1 z1 - z2,  z2' = z1 - l2 z2 - eta sw(z2) + d,
// and at rest z2 = -l1 z1 with (1 + l1 l2) z1 + eta sw(l1 z1) = -d (sw odd). The position error
// p - p_r = -z1 is therefore, per axis:
//   eta = 0:            d_j / (1 + l1_j l2_j)                              (rbsmc.md)
//   tanh, eta > |d|:    the root of (1 + l1 l2) e + eta tanh(l1 e / delta_p) = d  (e = -z1)
// The z axis differs only in the transient (it is exact at every attitude with
// attitude_coupled), not at rest.

class LastSample final : public sim::SampleObserver {
 public:
  void OnSample(std::int64_t /*k*/, const sim::Sample& s) override { last = s; }
  sim::Sample last;
};

constexpr double kSettleTime = 40.0;  // s

/// Error p - p_r at the end of a hover against constant d, starting at rest on the setpoint.
V3 SteadyError(const RbSmcGains& g,
               const V3& d,
               double yaw,
               sim::SimulationResult* result,
               double step = 1e-3) {
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const RbSmcController c(g, a);
  scenario::Scenario s;
  const V3 p_r(1.0, -2.0, 3.0);
  s.reference = scenario::Reference::Setpoint(p_r, yaw);
  s.initial.p = p_r;
  s.initial.q = V3(0.0, 0.0, yaw);
  for (int i = 0; i < 3; ++i) s.d.axes[i].offset = d[i];
  const sim::ClosedLoop loop(a, c, s);
  sim::SimulationOptions o;
  o.duration = kSettleTime;
  o.step = step;
  o.sample_period = step;
  LastSample last;
  *result = sim::Simulate(loop, o, &last);
  return last.last.x.p - p_r;
}

// Tolerance of the eta = 0 prediction. The outer loop's slowest mode with the gains below decays
// at Re(lambda) = -(l1 + l2)/2 = -1.1 1/s (x axis: l1 = 2, l2 = 0.2), the inner loop and filter
// at >= 20 1/s; from an initial offset <= |d|/(1 + l1 l2) < 3 m the transient left after 40 s is
// < 3 e^-44 ~ 2e-19 m. RK4 keeps the equilibrium of the ODE exactly, so what remains is rounding
// (~1e-15 m on p ~ 3 m). 1e-9 m is far above both and far below any modelling error the test
// must catch: a small-angle approximation at the 17 deg tilt of the second case would be off by
// ~(1 - cos 17 deg) ~ 4% of the 0.5 m error.
constexpr double kSteadyErrorTol = 1e-9;  // m

RbSmcGains DistinctAxisGains() {
  RbSmcGains g = RbSmcGains::StartingGains();
  g.l1 = V3(2.0, 2.5, 3.0);  // distinct per axis: a swapped axis fails
  g.l2 = V3(0.2, 0.5, 1.0);
  return g;
}

TEST(RbSmcSteadyErrorTest, PureBacksteppingLeavesDOverOnePlusL1L2PerAxis) {
  RbSmcGains g = DistinctAxisGains();
  g.eta.setZero();  // pure backstepping
  // Small tilt (~4 deg) and large tilt (~20 deg, d_x, d_y = 3, -2 m/s^2).
  for (const V3& d : {V3(0.5, -0.3, 0.4), V3(3.0, -2.0, 1.0)}) {
    for (auto inv : {RbSmcThrustInversion::kAttitudeCoupled, RbSmcThrustInversion::kExact}) {
      for (auto der : {RbSmcAttitudeDerivatives::kFilter, RbSmcAttitudeDerivatives::kZero}) {
        g.options = {.switching = RbSmcSwitching::kTanh,
                     .thrust_inversion = inv,
                     .attitude_derivatives = der};
        sim::SimulationResult result;
        const V3 e = SteadyError(g, d, std::numbers::pi / 4, &result);
        ASSERT_TRUE(result.ok()) << result.message;
        const V3 predicted = d.cwiseQuotient(V3::Ones() + g.l1.cwiseProduct(g.l2));
        EXPECT_TRUE(MatricesNear(e, predicted, kSteadyErrorTol))
            << "d " << d.transpose() << ", " << ToString(inv) << ", " << ToString(der);
      }
    }
  }
}

/// Root e of (1 + l1 l2) e + eta tanh(l1 e / delta) = d (left side increasing in e).
double TanhSteadyError(double l1, double l2, double eta, double delta, double d) {
  double lo = -std::abs(d), hi = std::abs(d);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    ((1.0 + l1 * l2) * mid + eta * std::tanh(l1 * mid / delta) < d ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(RbSmcSteadyErrorTest, SwitchingGainAboveTheDisturbanceMakesTheErrorMuchSmaller) {
  RbSmcGains g = DistinctAxisGains();  // eta = 4 > |d_j|, delta_p = 0.05 (starting gains)
  const V3 d(1.0, -0.6, 0.8);
  ASSERT_TRUE((g.eta.array() > d.cwiseAbs().array()).all());
  const V3 backstepping = d.cwiseQuotient(V3::Ones() + g.l1.cwiseProduct(g.l2));
  // tanh: the exact root above, to the same tolerance as the eta = 0 case (the linearised outer
  // loop in the boundary layer decays faster still: its gain is l2 + eta/delta_p).
  {
    g.options.switching = RbSmcSwitching::kTanh;
    sim::SimulationResult result;
    const V3 e = SteadyError(g, d, 0.3, &result);
    ASSERT_TRUE(result.ok()) << result.message;
    V3 predicted;
    for (int j = 0; j < 3; ++j) {
      predicted[j] = TanhSteadyError(g.l1[j], g.l2[j], g.eta[j], g.delta_p, d[j]);
    }
    EXPECT_TRUE(MatricesNear(e, predicted, kSteadyErrorTol));
    // "Much smaller": with delta_p = 0.05 the root is about delta_p atanh(d/eta)/l1, a few
    // percent of the backstepping error; 10% is the bound.
    for (int j = 0; j < 3; ++j) EXPECT_LT(std::abs(e[j]), 0.1 * std::abs(backstepping[j])) << j;
  }
  // sgn. z axis: the thrust acts on z'' directly, so z2 = 0 is a true sliding surface and z1 -> 0;
  // what is left is the discrete-time chattering of a fixed-step integrator, O(h) (0.18 mm at
  // h = 1 ms here). Checked: < 1% of the backstepping error, and halving h halves it (to 20%).
  // x and y: the switching reaches x'' only through the command filter and the attitude loop, so
  // z2_x = 0 cannot be a sliding surface (relative degree > 1): the relay limit-cycles through
  // the filter, in continuous time too (the error, 12 mm on x, does not shrink with h). It is
  // still much smaller than backstepping's: the bound is 5% of it (measured 1.7% on x, 1.5% on y).
  {
    g.options.switching = RbSmcSwitching::kSgn;
    V3 e[2];
    for (int i = 0; i < 2; ++i) {
      sim::SimulationResult result;
      e[i] = SteadyError(g, d, 0.3, &result, i == 0 ? 1e-3 : 5e-4);
      ASSERT_TRUE(result.ok()) << result.message;
      EXPECT_LT(std::abs(e[i][2]), 0.01 * std::abs(backstepping[2])) << "h index " << i;
      for (int j = 0; j < 2; ++j) {
        EXPECT_LT(std::abs(e[i][j]), 0.05 * std::abs(backstepping[j])) << "axis " << j;
      }
    }
    EXPECT_NEAR(e[1][2] / e[0][2], 0.5, 0.1) << "z chattering error should be O(h)";
  }
}

// ---------------------------------------------------------------------------------------------
// The paper scenario with the starting gains of problems/ha_park_2022_rbsmc.yaml.

TEST(RbSmcPaperScenarioTest, StartingGainsCompleteAndTrack) {
  // Prediction of the steady RMSE over [20, 60] s. With eta > |d| and tanh, a constant d leaves
  // per axis the boundary-layer offset of the steady-error test above (the root of
  // (1 + l1 l2) e + eta tanh(l1 e/delta_p) = d_j: [19.2, 8.5, 14.4] mm for the paper's d), and
  // the rest is small: the reference's acceleration is fed forward and reaches the attitude
  // through the filter's ~2/omega_n = 33 ms lag (0.5 m/s^2 at pi/10 rad/s: ~5e-3 m/s^2, i.e.
  // ~3e-5 m against Kp = 1 + l1 (l2 + eta/delta_p) = 152 1/s^2); tau_d leaves an attitude error
  // |tau_d| / (|j w + k + eps/delta_a| |j w + c|) <= 3.4 mrad (theta at pi rad/s), i.e.
  // g 3.4e-3 / |Kp - w^2 + j Kd w| ~ 0.15 mm. So the RMSE is the norm of the offsets to well
  // within 10%, the tolerance; a broken switching term (pure backstepping leaves
  // |d|/(1 + l1 l2) = 2.2 m), a lost inner-loop rejection of tau_d or a limit cycle fails it.
  constexpr double kRmseRelTol = 0.10;
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const RbSmcGains g = RbSmcGains::StartingGains();
  const RbSmcController c(g, a);
  sim::SimulationOptions o;  // as problems/ha_park_2022_rbsmc.yaml
  o.duration = 60.0;
  o.step = 1e-3;
  o.sample_period = 1e-3;
  cost::MetricsOptions m;
  m.t_ss = 20.0;
  m.settling_band = 0.05;
  const scenario::Scenario s = quadtune::testing::PaperScenario();
  const cost::RunOutput run = cost::RunScenario(a, c, s, o, m, /*trace_decimation=*/0);
  ASSERT_EQ(run.metrics.status, "ok") << run.metrics.message;
  V3 offset;
  for (int j = 0; j < 3; ++j) {
    offset[j] = TanhSteadyError(g.l1[j], g.l2[j], g.eta[j], g.delta_p, s.d.axes[j].offset);
  }
  EXPECT_NEAR(run.metrics.rmse_steady, offset.norm(), kRmseRelTol * offset.norm())
      << "per axis " << run.metrics.rmse_steady_axis.transpose() << " vs offsets "
      << offset.transpose();
  EXPECT_TRUE(run.metrics.attitude_settled);
}

}  // namespace
}  // namespace quadtune::control
