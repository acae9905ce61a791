// The closed-loop identities of the law in src/control/dob_dsc_controller.h (its error dynamics),
// checked at random states with exact time derivatives: ComputeDobDscTerms is instantiated with
// a dual number whose derivative parts are the closed-loop x' (plant accelerations from
// PlantAccelerations with the true disturbances, controller z' from the law itself). Every
// identity is exact algebra, so both sides agree to rounding (kIdentityTol of the term scale).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include "control/dob_dsc_controller.h"
#include "model/plant.h"
#include "test_utils/dual.h"
#include "test_utils/matrices_near.h"
#include "test_utils/paper_problem.h"
#include "test_utils/tolerances.h"

namespace quadtune::control {
namespace {

using quadtune::testing::Derivs;
using quadtune::testing::Dual;
using quadtune::testing::kIdentityTol;
using quadtune::testing::MakeDual;
using quadtune::testing::MatricesNear;
using quadtune::testing::Values;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;
using Z11 = Eigen::Matrix<double, 11, 1>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// One point of the closed loop: state, reference, true disturbances, and every derivative.
struct FlowPoint {
  model::RigidState x;
  scenario::ReferenceSample r;
  Z11 z;
  V3 d, tau_d;
  // Derived:
  DobDscTerms<double> o;
  DobDscTerms<Dual> od;  // value = o, derivative = d/dt along the closed loop
  V3 p_ddot, q_ddot;
  Z11 z_dot;
  V3 dtilde, tautilde;
  double scale = 1.0;  // magnitude of the terms, for relative tolerances
};

void Evaluate(const DobDscGains& k, const model::Airframe& a, FlowPoint* f) {
  f->o = ComputeDobDscTerms<double>(k, a, f->x.p, f->x.p_dot, f->x.q, f->x.q_dot, f->r, f->z);
  model::PlantAccelerations(a, f->x, f->o.F, f->o.tau, f->d, f->tau_d, &f->p_ddot, &f->q_ddot);
  f->z_dot << f->o.alphabar1_dot, f->o.alphabar2_dot, f->o.rho1_dot, f->o.rho2_dot;
  scenario::ReferenceSampleT<Dual> rd;
  // The law must not use p_r'''' or psi_r'''' (not available): NaN derivatives would show it.
  rd.p = MakeDual<3>(f->r.p, f->r.v);
  rd.v = MakeDual<3>(f->r.v, f->r.a);
  rd.a = MakeDual<3>(f->r.a, f->r.j);
  rd.j = MakeDual<3>(f->r.j, V3::Constant(kNaN));
  rd.psi = Dual(f->r.psi, f->r.psi_dot);
  rd.psi_dot = Dual(f->r.psi_dot, f->r.psi_ddot);
  rd.psi_ddot = Dual(f->r.psi_ddot, f->r.psi_dddot);
  rd.psi_dddot = Dual(f->r.psi_dddot, kNaN);
  f->od = ComputeDobDscTerms<Dual>(k,
                                   a,
                                   MakeDual<3>(f->x.p, f->x.p_dot),
                                   MakeDual<3>(f->x.p_dot, f->p_ddot),
                                   MakeDual<3>(f->x.q, f->x.q_dot),
                                   MakeDual<3>(f->x.q_dot, f->q_ddot),
                                   rd,
                                   MakeDual<11>(f->z, f->z_dot));
  f->dtilde = f->d - f->o.d_hat;
  f->tautilde = f->tau_d - f->o.tau_hat;
  f->scale = 1.0 + std::max({f->p_ddot.cwiseAbs().maxCoeff(),
                             f->q_ddot.cwiseAbs().maxCoeff(),
                             f->z_dot.cwiseAbs().maxCoeff(),
                             std::abs(f->o.zeta) * f->o.Sq_theta,
                             f->o.Y.cwiseProduct(f->o.e_2).cwiseAbs().maxCoeff(),
                             f->o.e_1.cwiseAbs().maxCoeff(),
                             f->o.e_3.cwiseAbs().maxCoeff()});
}

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}
V3 Uniform3(std::mt19937_64& rng, double lo, double hi) {
  return V3(Uniform(rng, lo, hi), Uniform(rng, lo, hi), Uniform(rng, lo, hi));
}

/// Random state with |phi|, |theta| < 1 rad, random controller state, reference and true
/// disturbances at a random t of `s`. Points with |eps_1| < 0.1 are redrawn (zeta there is a
/// tiny divisor and the scale of the terms explodes; the identities still hold but say less).
FlowPoint RandomPoint(std::mt19937_64& rng,
                      const DobDscGains& k,
                      const model::Airframe& a,
                      const scenario::Scenario& s) {
  for (;;) {
    FlowPoint f;
    const double t = Uniform(rng, 0.0, 60.0);
    f.x.p = Uniform3(rng, -8.0, 8.0);
    f.x.p_dot = Uniform3(rng, -3.0, 3.0);
    f.x.q = V3(Uniform(rng, -1.0, 1.0),
               Uniform(rng, -1.0, 1.0),
               Uniform(rng, -std::numbers::pi, std::numbers::pi));
    f.x.q_dot = Uniform3(rng, -2.0, 2.0);
    f.z << Uniform(rng, -0.8, 0.8), Uniform(rng, -0.8, 0.8), Uniform3(rng, -2.0, 2.0),
        Uniform3(rng, -30.0, 30.0), Uniform3(rng, -30.0, 30.0);
    f.r = s.reference.Sample(t);
    f.d = s.d.Value(t);
    f.tau_d = s.tau_d.Value(t);
    Evaluate(k, a, &f);
    if (std::abs(f.o.eps1) >= 0.1) return f;
  }
}

DobDscGains RandomGains(std::mt19937_64& rng) {
  DobDscGains k;
  k.K1 = Uniform3(rng, 0.5, 20.0);
  k.K2 = Uniform3(rng, 0.5, 20.0);
  k.K3 = Uniform3(rng, 0.5, 20.0);
  k.L1 = Uniform3(rng, 0.5, 50.0);
  k.L2 = Uniform3(rng, 0.5, 50.0);
  k.Gamma_p = Uniform3(rng, 0.2, 3.0);
  k.Gamma1 = V2(Uniform(rng, 0.005, 0.3), Uniform(rng, 0.005, 0.3));
  k.Gamma2 = Uniform3(rng, 0.005, 0.3);
  k.eps2 = Uniform(rng, 0.1, 2.0);
  return k;
}

model::Airframe RandomAirframe(std::mt19937_64& rng) {
  model::Airframe a = quadtune::testing::PaperAirframe();
  a.m = Uniform(rng, 0.03, 10.0);
  a.J = Uniform3(rng, 1e-3, 0.3);
  a.g = Uniform(rng, 9.7, 9.9);
  return a;
}

/// A scenario whose yaw reference moves, so that the psi_r' and psi_r'' terms are exercised
/// (the paper holds psi_r = pi/4), with a non-constant force disturbance too.
scenario::Scenario MovingYawScenario() {
  scenario::Scenario s = quadtune::testing::PaperScenario();
  std::array<scenario::SinusoidSignal, 3> p = s.reference.position();
  p[2].terms.push_back({0.7, 1.3, 0.2});
  const scenario::SinusoidSignal psi{.offset = 0.3, .terms = {{0.9, 0.8, -0.4}, {0.2, 2.1, 1.0}}};
  s.reference = scenario::Reference(p, psi, "sinusoids");
  s.d.axes[0].terms.push_back({1.5, 2.0, 0.3});
  s.d.axes[2].terms.push_back({-0.8, 5.0, 0.0});
  return s;
}

/// A configuration of the identity checks: gains, airframe, scenario.
struct Config {
  std::string name;
  DobDscGains k;
  model::Airframe a;
  scenario::Scenario s;
};

std::vector<Config> Configs() {
  std::mt19937_64 rng(99);
  std::vector<Config> out;
  out.push_back({"paper",
                 DobDscGains::HaPark2022(),
                 quadtune::testing::PaperAirframe(),
                 quadtune::testing::PaperScenario()});
  out.push_back({"paper gains, moving yaw",
                 DobDscGains::HaPark2022(),
                 quadtune::testing::PaperAirframe(),
                 MovingYawScenario()});
  for (int i = 0; i < 4; ++i) {
    out.push_back({"random gains and airframe " + std::to_string(i),
                   RandomGains(rng),
                   RandomAirframe(rng),
                   MovingYawScenario()});
  }
  return out;
}

constexpr int kPointsPerConfig = 200;

/// Runs `check(config, point)` on kPointsPerConfig random points of every configuration.
template <typename Check>
void ForEachPoint(std::uint64_t seed, Check&& check) {
  std::mt19937_64 rng(seed);
  for (const Config& c : Configs()) {
    for (int i = 0; i < kPointsPerConfig; ++i) {
      const FlowPoint f = RandomPoint(rng, c.k, c.a, c.s);
      SCOPED_TRACE(c.name + ", point " + std::to_string(i));
      check(c, f);
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
}

TEST(DobDscIdentitiesTest, DualInstantiationHasTheSameValues) {
  ForEachPoint(1, [](const Config&, const FlowPoint& f) {
    const double tol = kIdentityTol * f.scale;
    ASSERT_TRUE(MatricesNear(Values(f.od.e_1), f.o.e_1, tol));
    ASSERT_TRUE(MatricesNear(Values(f.od.alpha2), f.o.alpha2, tol));
    ASSERT_TRUE(MatricesNear(Values(f.od.tau), f.o.tau, tol * f.scale));
    ASSERT_TRUE(MatricesNear(Values(f.od.rho1_dot), f.o.rho1_dot, tol));
    ASSERT_NEAR(f.od.F.v, f.o.F, tol * f.scale);
    // Every derivative the identities use is finite (the law reads no 4th derivative of r).
    ASSERT_TRUE(Derivs(f.od.e_1).allFinite());
    ASSERT_TRUE(Derivs(f.od.e_2).allFinite());
    ASSERT_TRUE(Derivs(f.od.e_3).allFinite());
    ASSERT_TRUE(Derivs(f.od.alpha2).allFinite());
    ASSERT_TRUE(std::isfinite(f.od.F.d));
  });
}

TEST(DobDscIdentitiesTest, PositionErrorRatesFollowThePlant) {
  // e_p' is e_p_dot, e_p'' = p'' - p_r'', and e_1' = Phi'(psi) psi' s + Phi(psi) s' with
  // s = e_p' + Gamma_p e_p (differentiated by hand here).
  ForEachPoint(2, [](const Config& c, const FlowPoint& f) {
    const double tol = kIdentityTol * f.scale;
    ASSERT_TRUE(MatricesNear(Derivs(f.od.e_p), f.o.e_p_dot, tol));
    ASSERT_TRUE(MatricesNear(Derivs(f.od.e_p_dot), f.p_ddot - f.r.a, tol));
    const V3 s = f.o.e_p_dot + c.k.Gamma_p.cwiseProduct(f.o.e_p);
    const V3 s_dot = f.p_ddot - f.r.a + c.k.Gamma_p.cwiseProduct(f.o.e_p_dot);
    const double psi = f.x.q[2], psi_dot = f.x.q_dot[2];
    Eigen::Matrix3d Phi, dPhi;
    Phi << std::cos(psi), std::sin(psi), 0, std::sin(psi), -std::cos(psi), 0, 0, 0, 1;
    dPhi << -std::sin(psi), std::cos(psi), 0, std::cos(psi), std::sin(psi), 0, 0, 0, 0;
    ASSERT_TRUE(MatricesNear(f.o.e_1, Phi * s, tol));
    ASSERT_TRUE(MatricesNear(Derivs(f.od.e_1), psi_dot * dPhi * s + Phi * s_dot, tol));
  });
}

TEST(DobDscIdentitiesTest, E13DecaysAtK13DrivenByTheVerticalEstimationError) {
  // e13' = -k13 e13 + dtilde_3 (eps_1 != 0).
  ForEachPoint(3, [](const Config& c, const FlowPoint& f) {
    const double lhs = f.od.e_1[2].d;
    const double rhs = -c.k.K1[2] * f.o.e_1[2] + f.dtilde[2];
    ASSERT_NEAR(lhs, rhs, kIdentityTol * f.scale);
  });
}

TEST(DobDscIdentitiesTest, E11AndE12FollowEquation12With15) {
  // e11' = (e22 + w12) zeta - psi' e12 - k11 e11 + dtilde_1 c_psi + dtilde_2 s_psi
  // e12' = (e21 + w11) zeta Sq_theta + psi' e11 - k12 e12 + dtilde_1 s_psi - dtilde_2 c_psi
  ForEachPoint(4, [](const Config& c, const FlowPoint& f) {
    const DobDscTerms<double>& o = f.o;
    const double cp = std::cos(f.x.q[2]), sp = std::sin(f.x.q[2]), psi_dot = f.x.q_dot[2];
    const double e11_dot = (o.e_2[1] + o.w1[1]) * o.zeta - psi_dot * o.e_1[1] -
                           c.k.K1[0] * o.e_1[0] + f.dtilde[0] * cp + f.dtilde[1] * sp;
    const double e12_dot = (o.e_2[0] + o.w1[0]) * o.zeta * o.Sq_theta + psi_dot * o.e_1[0] -
                           c.k.K1[1] * o.e_1[1] + f.dtilde[0] * sp - f.dtilde[1] * cp;
    ASSERT_NEAR(f.od.e_1[0].d, e11_dot, kIdentityTol * f.scale);
    ASSERT_NEAR(f.od.e_1[1].d, e12_dot, kIdentityTol * f.scale);
  });
}

TEST(DobDscIdentitiesTest, ForceObserverEstimateFollowsEquation17) {
  // dhat' = L_1 dtilde + Phi(psi) e_1.
  ForEachPoint(5, [](const Config& c, const FlowPoint& f) {
    const double cp = std::cos(f.x.q[2]), sp = std::sin(f.x.q[2]);
    const V3& e1 = f.o.e_1;
    const V3 Phi_e1(cp * e1[0] + sp * e1[1], sp * e1[0] - cp * e1[1], e1[2]);
    ASSERT_TRUE(MatricesNear(
        Derivs(f.od.d_hat), c.k.L1.cwiseProduct(f.dtilde) + Phi_e1, kIdentityTol * f.scale));
  });
}

TEST(DobDscIdentitiesTest, TorqueObserverEstimateFollowsEquation29) {
  // tauhat' = L_2 tautilde + e_3.
  ForEachPoint(6, [](const Config& c, const FlowPoint& f) {
    ASSERT_TRUE(MatricesNear(
        Derivs(f.od.tau_hat), c.k.L2.cwiseProduct(f.tautilde) + f.o.e_3, kIdentityTol * f.scale));
  });
}

TEST(DobDscIdentitiesTest, E3FollowsTheClosedLoopOfEquation27) {
  // e_3' = -K_3 e_3 + tautilde - Y e_2.
  ForEachPoint(7, [](const Config& c, const FlowPoint& f) {
    ASSERT_TRUE(
        MatricesNear(Derivs(f.od.e_3),
                     -c.k.K3.cwiseProduct(f.o.e_3) + f.tautilde - f.o.Y.cwiseProduct(f.o.e_2),
                     kIdentityTol * f.scale));
  });
}

TEST(DobDscIdentitiesTest, E2FollowsTheClosedLoopOfEquation22) {
  // e_2' = -K_2 e_2 + Y (e_3 + w_2) - [e12 zeta Sq_theta; e11 zeta; 0].
  ForEachPoint(8, [](const Config& c, const FlowPoint& f) {
    const DobDscTerms<double>& o = f.o;
    const V3 coupling(o.e_1[1] * o.zeta * o.Sq_theta, o.e_1[0] * o.zeta, 0.0);
    ASSERT_TRUE(
        MatricesNear(Derivs(f.od.e_2),
                     -c.k.K2.cwiseProduct(o.e_2) + o.Y.cwiseProduct(o.e_3 + o.w2) - coupling,
                     kIdentityTol * f.scale));
  });
}

TEST(DobDscIdentitiesTest, E2RateIsEquation19) {
  // e_2' = Y (e_3 + alpha_2 + w_2) + [Gamma_1^-1 w_1; -psi_r'].
  ForEachPoint(9, [](const Config& c, const FlowPoint& f) {
    const DobDscTerms<double>& o = f.o;
    const V3 filter(o.w1[0] / c.k.Gamma1[0], o.w1[1] / c.k.Gamma1[1], -f.r.psi_dot);
    ASSERT_TRUE(MatricesNear(Derivs(f.od.e_2),
                             o.Y.cwiseProduct(o.e_3 + o.alpha2 + o.w2) + filter,
                             kIdentityTol * f.scale));
  });
}

TEST(DobDscIdentitiesTest, FiltersAreFirstOrderLagsOfTheVirtualControls) {
  // Gamma_i alphabar_i' + alphabar_i = alpha_i, i.e. alphabar_i' = -Gamma_i^-1 w_i, and the
  // controller's z' carries exactly these rates.
  ForEachPoint(10, [](const Config& c, const FlowPoint& f) {
    const DobDscTerms<double>& o = f.o;
    const double tol = kIdentityTol * f.scale;
    ASSERT_TRUE(
        MatricesNear(c.k.Gamma1.cwiseProduct(Derivs(f.od.alphabar1)) + o.alphabar1, o.alpha1, tol));
    ASSERT_TRUE(
        MatricesNear(c.k.Gamma2.cwiseProduct(Derivs(f.od.alphabar2)) + o.alphabar2, o.alpha2, tol));
    ASSERT_TRUE(MatricesNear(Derivs(f.od.alphabar1), -o.w1.cwiseQuotient(c.k.Gamma1), tol));
    ASSERT_TRUE(MatricesNear(Derivs(f.od.alphabar2), -o.w2.cwiseQuotient(c.k.Gamma2), tol));
    ASSERT_TRUE(MatricesNear(o.w1, o.alphabar1 - o.alpha1, 0.0));
    ASSERT_TRUE(MatricesNear(o.w2, o.alphabar2 - o.alpha2, 0.0));
  });
}

TEST(DobDscIdentitiesTest, ThrustIsMassTimesZetaOverTheTiltCosines) {
  // F = m zeta Sq_theta Sq_phi with Sq = 1/cos for |angle| < pi/2; the vertical component of the
  // thrust acceleration is then exactly zeta, and zeta = eps_1 away from eps_1 = 0.
  ForEachPoint(11, [](const Config& c, const FlowPoint& f) {
    const double cphi = std::cos(f.x.q[0]), cth = std::cos(f.x.q[1]);
    const double tol = kIdentityTol * f.scale;
    ASSERT_EQ(f.o.zeta, f.o.eps1);
    ASSERT_NEAR(f.o.Sq_phi, 1.0 / cphi, tol);
    ASSERT_NEAR(f.o.Sq_theta, 1.0 / cth, tol);
    ASSERT_NEAR(f.o.F, c.a.m * f.o.zeta / (cphi * cth), tol * c.a.m);
    ASSERT_NEAR(model::ThrustDirection<double>(f.x.q)[2] * f.o.F / c.a.m, f.o.zeta, tol);
    // eps_1 = -k13 e13 - f13 - dhat_3 with f13 = -g - z_r'' + gp3 e_z'.
    const double f13 = -c.a.g - f.r.a[2] + c.k.Gamma_p[2] * f.o.e_p_dot[2];
    ASSERT_NEAR(f.o.eps1, -c.k.K1[2] * f.o.e_1[2] - f13 - f.o.d_hat[2], tol);
  });
}

TEST(DobDscIdentitiesTest, LyapunovCrossTermsCancelWithConstantDisturbances) {
  // With d and tau_d constant, V = (|e1|^2 + |e2|^2 + |e3|^2 + |dtilde|^2 + |tautilde|^2) / 2
  // has, along the flow, V' = -e1'K1 e1 - e2'K2 e2 - e3'K3 e3 - dtilde'L1 dtilde
  //   - tautilde'L2 tautilde + zeta e11 w12 + zeta Sq_theta e12 w11 + e2' Y w2:
  // every cross term (e1-dtilde, e1-e2, e2-e3, e3-tautilde) cancels. With the filter terms
  // V_w = (|w1|^2 + |w2|^2) / 2, V_w' = -w'Gamma^-1 w - w . alpha' (alpha' exact from the duals).
  std::mt19937_64 rng(12);
  for (const Config& base : Configs()) {
    Config c = base;
    scenario::Scenario s = c.s;
    // Constant disturbances: the offsets of random size, no sinusoid.
    for (int i = 0; i < 3; ++i) {
      s.d.axes[i] = {.offset = Uniform(rng, -3.0, 3.0), .terms = {}};
      s.tau_d.axes[i] = {.offset = Uniform(rng, -5.0, 5.0), .terms = {}};
    }
    for (int n = 0; n < kPointsPerConfig; ++n) {
      const FlowPoint f = RandomPoint(rng, c.k, c.a, s);
      SCOPED_TRACE(c.name + ", point " + std::to_string(n));
      const DobDscTerms<Dual>& od = f.od;
      const DobDscTerms<double>& o = f.o;
      const Eigen::Matrix<Dual, 3, 1> dtilde = f.d.cast<Dual>() - od.d_hat;
      const Eigen::Matrix<Dual, 3, 1> tautilde = f.tau_d.cast<Dual>() - od.tau_hat;
      const Dual V = 0.5 * (od.e_1.squaredNorm() + od.e_2.squaredNorm() + od.e_3.squaredNorm() +
                            dtilde.squaredNorm() + tautilde.squaredNorm());
      const double rhs =
          -o.e_1.dot(c.k.K1.cwiseProduct(o.e_1)) - o.e_2.dot(c.k.K2.cwiseProduct(o.e_2)) -
          o.e_3.dot(c.k.K3.cwiseProduct(o.e_3)) - f.dtilde.dot(c.k.L1.cwiseProduct(f.dtilde)) -
          f.tautilde.dot(c.k.L2.cwiseProduct(f.tautilde)) + o.zeta * o.e_1[0] * o.w1[1] +
          o.zeta * o.Sq_theta * o.e_1[1] * o.w1[0] + o.e_2.dot(o.Y.cwiseProduct(o.w2));
      // Terms are products of two quantities of size <= scale.
      const double tol = kIdentityTol * f.scale * f.scale;
      ASSERT_NEAR(V.d, rhs, tol);
      const Dual Vw = 0.5 * (od.w1.squaredNorm() + od.w2.squaredNorm());
      const double rhs_w = -o.w1.dot(o.w1.cwiseQuotient(c.k.Gamma1)) -
                           o.w2.dot(o.w2.cwiseQuotient(c.k.Gamma2)) - o.w1.dot(Derivs(od.alpha1)) -
                           o.w2.dot(Derivs(od.alpha2));
      const double scale_w =
          1.0 + Derivs(od.alpha1).cwiseAbs().maxCoeff() + Derivs(od.alpha2).cwiseAbs().maxCoeff();
      ASSERT_NEAR(Vw.d, rhs_w, kIdentityTol * f.scale * scale_w);
    }
  }
}

}  // namespace
}  // namespace quadtune::control
