// DOB-DSC in closed loop: the observer error dynamics over whole runs, against closed forms.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <ostream>

#include "control/dob_dsc_controller.h"
#include "sim/closed_loop.h"
#include "sim/simulate.h"
#include "sim/trace.h"
#include "test_utils/matrices_near.h"
#include "test_utils/paper_problem.h"
#include "test_utils/tolerances.h"

namespace quadtune::control {
namespace {

using V3 = Eigen::Vector3d;

/// Closed form of [e13; dtilde3]' = [[-k, 1], [-1, -L]] [e13; dtilde3] from [0; d]: with
/// mu = -(k + L)/2 and delta = sqrt(((k - L)/2)^2 - 1) (real for |k - L| > 2),
/// exp(A t) = exp(mu t) (cosh(delta t) I + sinh(delta t)/delta (A - mu I)).
struct VerticalObserverModes {
  double k, L, d;
  [[nodiscard]] double mu() const { return -(k + L) / 2; }
  [[nodiscard]] double delta() const { return std::sqrt((k - L) * (k - L) / 4 - 1); }
  [[nodiscard]] double e13(double t) const {
    return std::exp(mu() * t) * std::sinh(delta() * t) / delta() * d;
  }
  [[nodiscard]] double dtilde(double t) const {
    return std::exp(mu() * t) *
           (std::cosh(delta() * t) + (k - L) / (2 * delta()) * std::sinh(delta() * t)) * d;
  }
};

struct VerticalCase {
  double k13, L1;
};

void PrintTo(const VerticalCase& c, std::ostream* os) {
  *os << "k13 = " << c.k13 << ", L1 = " << c.L1;
}

class VerticalObserverTest : public ::testing::TestWithParam<VerticalCase> {};

TEST_P(VerticalObserverTest, EstimationErrorFollowsTheClosedFormOfItsLinearDynamics) {
  // Hover at a setpoint, constant vertical force disturbance d3, observers starting at zero.
  // Nothing acts sideways, so x, y and the attitude stay exactly at rest, eps_1 stays near g
  // (!= 0) and the vertical errors obey exactly (equations.md, (17) and e13'):
  //   e13' = -k13 e13 + dtilde3,   dtilde3' = -L1 dtilde3 - e13,
  // a linear system whose solution is known in closed form.
  const VerticalCase c = GetParam();
  DobDscGains k = DobDscGains::HaPark2022();
  k.K1[2] = c.k13;
  k.L1 = V3::Constant(c.L1);
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const DobDscController controller(k, a);
  const double d3 = 2.0;
  const V3 p_r(1.0, -1.0, 2.0);
  scenario::Scenario s;
  s.reference = scenario::Reference::Setpoint(p_r, 0.0);
  s.initial.p = p_r;
  s.d.axes[2].offset = d3;
  const sim::ClosedLoop loop(a, controller, s);
  sim::SimulationOptions o;
  o.duration = 3.0;
  o.step = 1e-3;
  sim::TraceRecorder trace(1);
  const sim::SimulationResult res = sim::Simulate(loop, o, &trace);
  ASSERT_TRUE(res.ok()) << res.message;
  ASSERT_EQ(trace.samples().size(), 3001u);
  const VerticalObserverModes modes{c.k13, c.L1, d3};
  // RK4 (h = 1e-3) on modes of rate |lambda| <= k13 + L1: global error
  // ~ T |lambda|^5 h^4 / 120 relative for the slow mode (< 1e-8 here) and |lambda h|^4 / 120
  // (< 2e-6) on the fast mode, whose amplitude is ~d/(k13 - L1); 1e-6 |d| covers both.
  const double tol = 1e-6 * d3;
  for (const sim::Sample& smp : trace.samples()) {
    const double e13 = smp.x.p_dot[2] - smp.r.v[2] + k.Gamma_p[2] * (smp.x.p[2] - smp.r.p[2]);
    const double dtilde3 = smp.d[2] - smp.s.d_hat[2];
    ASSERT_NEAR(e13, modes.e13(smp.t), tol) << "t = " << smp.t;
    ASSERT_NEAR(dtilde3, modes.dtilde(smp.t), tol) << "t = " << smp.t;
    // Sideways and rotational signals never move.
    ASSERT_EQ(smp.x.p[0], p_r[0]);
    ASSERT_EQ(smp.x.p[1], p_r[1]);
    ASSERT_TRUE(smp.x.q.isZero(0.0)) << smp.x.q.transpose();
    ASSERT_EQ(smp.s.d_hat[0], 0.0);
    ASSERT_EQ(smp.s.d_hat[1], 0.0);
  }
  // And it has decayed: both modes are stable.
  EXPECT_LT(std::abs(trace.samples().back().d[2] - trace.samples().back().s.d_hat[2]),
            std::abs(modes.dtilde(3.0)) + tol);
  EXPECT_LT(std::abs(modes.dtilde(3.0)), 1e-3 * d3);
}

INSTANTIATE_TEST_SUITE_P(Gains,
                         VerticalObserverTest,
                         ::testing::Values(VerticalCase{3.0, 10.0},  // the paper's
                                           VerticalCase{100.0, 10.0},
                                           VerticalCase{2.0, 25.0}));

TEST(DobDscObserverTest, DecaysAtL1WhenTheTrackingErrorStaysSmall) {
  // With k13 >> L1, e13 ~ dtilde3 / k13 stays small and dtilde3 ~ d exp(-L1 t). Precisely,
  // dtilde3/d = c_s exp(lambda_s t) + c_f exp(lambda_f t) with c_s + c_f = 1,
  // lambda_s = mu + delta = -L1 - eps, so
  //   |dtilde3/d - exp(-L1 t)| <= exp(-L1 t) (|c_f| + c_s eps t) + |c_f| exp(lambda_f t),
  // with eps ~ 1/(k13 - L1) and |c_f| ~ 1/(k13 - L1)^2: the observer's designed rate.
  const double k13 = 100.0, L1 = 10.0, d3 = 2.0;
  DobDscGains k = DobDscGains::HaPark2022();
  k.K1[2] = k13;
  k.L1 = V3::Constant(L1);
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const DobDscController controller(k, a);
  scenario::Scenario s;
  s.reference = scenario::Reference::Setpoint(V3::Zero(), 0.0);
  s.d.axes[2].offset = d3;
  const sim::ClosedLoop loop(a, controller, s);
  sim::SimulationOptions o;
  o.duration = 0.5;
  sim::TraceRecorder trace(1);
  ASSERT_TRUE(sim::Simulate(loop, o, &trace).ok());
  const VerticalObserverModes m{k13, L1, d3};
  const double ls = m.mu() + m.delta(), lf = m.mu() - m.delta();
  const double cs = (1 + (k13 - L1) / (2 * m.delta())) / 2, cf = 1 - cs;
  const double eps = -(ls + L1);
  ASSERT_GT(eps, 0.0);
  for (const sim::Sample& smp : trace.samples()) {
    const double t = smp.t;
    const double bound = std::exp(-L1 * t) * (std::abs(cf) + cs * eps * t) +
                         std::abs(cf) * std::exp(lf * t) + 1e-6;  // + RK4 error as above
    ASSERT_NEAR((smp.d[2] - smp.s.d_hat[2]) / d3, std::exp(-L1 * t), bound) << "t = " << t;
    ASSERT_LT(std::abs(smp.x.p[2]), 2e-3 * d3);  // e1 ~ 0: the vehicle barely moves
  }
}

TEST(DobDscObserverTest, PaperRunEstimationErrorObeysItsIntegralBound) {
  // d is constant in Section 4, so dtilde' = -L1 dtilde - Phi e1 = -L1 dtilde - s with
  // s = e_p' + Gamma_p e_p (Phi e1 = Phi Phi s = s). Hence for every axis and t >= t0:
  //   |dtilde_i(t)| <= exp(-L1 (t - t0)) |dtilde_i(t0)| + (1 - exp(-L1 (t - t0))) sup |s_i| / L1.
  // The sup is taken over the 1 ms samples; the signals are dominated by the 8 pi rad/s torque
  // disturbance, whose peak a 1 ms grid misses by 1 - cos(8 pi 5e-4) < 1e-4 relative: 1% slack.
  const DobDscGains k = DobDscGains::HaPark2022();
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const DobDscController controller(k, a);
  const scenario::Scenario s = quadtune::testing::PaperScenario();
  const sim::ClosedLoop loop(a, controller, s);
  sim::SimulationOptions o;
  o.duration = 60.0;
  // Checks the bound sample by sample from two starting times (no trace kept: 60001 samples).
  class BoundChecker final : public sim::SampleObserver {
   public:
    BoundChecker(const DobDscGains& gains, double start) : k_(gains), t0_(start) {}
    void OnSample(std::int64_t, const sim::Sample& smp) override {
      if (smp.t < t0_ - 1e-9) return;
      const V3 dtilde = smp.d - smp.s.d_hat;
      if (!started_) {
        dtilde0_ = dtilde;
        started_ = true;
      }
      const V3 si = smp.x.p_dot - smp.r.v + k_.Gamma_p.cwiseProduct(smp.x.p - smp.r.p);
      sup_s_ = sup_s_.cwiseMax(si.cwiseAbs());
      for (int j = 0; j < 3; ++j) {
        const double decay = std::exp(-k_.L1[j] * (smp.t - t0_));
        const double bound =
            decay * std::abs(dtilde0_[j]) + (1 - decay) * 1.01 * sup_s_[j] / k_.L1[j] + 1e-12;
        if (std::abs(dtilde[j]) > bound && violations_++ < 5) {
          ADD_FAILURE() << "axis " << j << ", t = " << smp.t << ", t0 = " << t0_ << ": |dtilde| "
                        << std::abs(dtilde[j]) << " > bound " << bound;
        }
      }
      ++checked_;
      last_dtilde_ = dtilde;
    }
    int violations_ = 0, checked_ = 0;
    V3 last_dtilde_ = V3::Zero();

   private:
    DobDscGains k_;
    double t0_;
    bool started_ = false;
    V3 dtilde0_ = V3::Zero(), sup_s_ = V3::Zero();
  };
  BoundChecker from_start(k, 0.0), from_20s(k, 20.0);
  sim::ObserverList both({&from_start, &from_20s});
  ASSERT_TRUE(sim::Simulate(loop, o, &both).ok());
  EXPECT_EQ(from_start.checked_, 60001);
  EXPECT_EQ(from_20s.checked_, 40001);
  EXPECT_EQ(from_start.violations_ + from_20s.violations_, 0);
  // The estimate converged: dtilde(0) = d = [2.5, 1.25, 2] is reduced by more than 10x.
  EXPECT_LT(from_start.last_dtilde_.cwiseAbs().maxCoeff(),
            0.1 * s.d.Value(0.0).cwiseAbs().minCoeff());
}

}  // namespace
}  // namespace quadtune::control
