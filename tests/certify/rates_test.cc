// alpha' by forward-mode differentiation against a central finite difference along the flow,
// the set-point construction round trip, V_T computed two ways, and the zeta bound attained.
#include <cmath>

#include <gtest/gtest.h>

#include "certify/lyapunov.h"
#include "certify/suprema.h"
#include "certify/theorem.h"
#include "common/random.h"
#include "test_utils/paper_problem.h"

namespace quadtune::certify {
namespace {

/// Round trip: StateFromErrors then ComputeDobDscTerms re-derives every coordinate through
/// tan(atan(.)), sin/cos and a few products of O(1..10) numbers: ~1e-15 each; the brief's 1e-9
/// leaves six orders of margin and still catches any wrong sign or term.
constexpr double kRoundTripTol = 1e-9;

/// V_T two ways sums the same ~20 squares in a different order: relative rounding ~20 eps.
constexpr double kVTRelTol = 1e-13;

/// Error coordinates of size ~scale, deterministic in `index`.
ErrorCoordinates RandomCoordinates(std::uint64_t index, double scale) {
  ErrorVector v;
  for (int k = 0; k < kErrorDims; ++k) {
    v[k] = scale * StandardNormalAt(SplitSeed(7, index), static_cast<std::uint64_t>(k));
  }
  Eigen::Vector3d e_p;
  for (int k = 0; k < 3; ++k) {
    e_p[k] = scale * StandardNormalAt(SplitSeed(8, index), static_cast<std::uint64_t>(k));
  }
  return ErrorCoordinates::Unpack(v, e_p);
}

scenario::Scenario NoiseFreePaperScenario() {
  scenario::Scenario s = testing::PaperScenario();
  s.noise = {};
  return s;
}

TEST(SetPoint, RoundTripsThroughTheLaw) {
  const model::Airframe a = testing::PaperAirframe();
  const control::DobDscGains g = control::DobDscGains::HaPark2022();
  const scenario::Scenario s = NoiseFreePaperScenario();
  for (std::uint64_t i = 0; i < 200; ++i) {
    const ErrorCoordinates c = RandomCoordinates(i, 0.3);
    const double t = 0.37 * static_cast<double>(i);
    const scenario::ReferenceSample r = s.reference.Sample(t);
    LoopState x;
    ASSERT_TRUE(StateFromErrors(g, a, c, r, s.d.Value(t), s.tau_d.Value(t), &x)) << i;
    const ErrorCoordinates back = ErrorsOf(g, a, x, r, s.d.Value(t), s.tau_d.Value(t));
    EXPECT_LE((back.Packed() - c.Packed()).cwiseAbs().maxCoeff(), kRoundTripTol) << i;
    EXPECT_LE((back.e_p - c.e_p).cwiseAbs().maxCoeff(), kRoundTripTol) << i;
  }
}

TEST(Lyapunov, VTTwoWays) {
  const model::Airframe a = testing::PaperAirframe();
  const control::DobDscGains g = control::DobDscGains::HaPark2022();
  const scenario::Scenario s = NoiseFreePaperScenario();
  const control::DobDscController controller(g, a);
  const sim::ClosedLoop loop(a, controller, s);
  for (std::uint64_t i = 0; i < 50; ++i) {
    const ErrorCoordinates c = RandomCoordinates(100 + i, 0.5);
    const double t = 1.3 * static_cast<double>(i);
    const scenario::ReferenceSample r = s.reference.Sample(t);
    LoopState x;
    ASSERT_TRUE(StateFromErrors(g, a, c, r, s.d.Value(t), s.tau_d.Value(t), &x));
    // (1) from the coordinates; (2) from the law's terms and the true disturbances;
    // (3) from the Jet pass of EvaluatePointRates.
    const double v1 = c.VT();
    const double v2 = LyapunovVT(TermsAt(g, a, x, r), s.d.Value(t), s.tau_d.Value(t));
    const double v3 = EvaluatePointRates(g, a, loop, t, x).V_T;
    EXPECT_NEAR(v2, v1, kVTRelTol * v1);
    EXPECT_NEAR(v3, v1, kVTRelTol * v1);
  }
}

/// alpha(t) along the flow of the noise-free loop at a state reached from x by RK4 over `h`.
LoopState Rk4(const sim::ClosedLoop& loop, double t, const LoopState& x, double h) {
  LoopState k1(x.size()), k2(x.size()), k3(x.size()), k4(x.size());
  const sim::NoiseSample n;
  loop.Derivative(t, x, n, &k1, nullptr);
  loop.Derivative(t + h / 2, x + h / 2 * k1, n, &k2, nullptr);
  loop.Derivative(t + h / 2, x + h / 2 * k2, n, &k3, nullptr);
  loop.Derivative(t + h, x + h * k3, n, &k4, nullptr);
  return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

TEST(AlphaRates, JetMatchesCentralFiniteDifferenceAlongTheFlow) {
  // h = 1e-5 s: the fastest modes are 1/Gamma = 100 1/s, so the O(h^2) truncation of the central
  // difference is (100 h)^2/6 ~ 2e-7 relative; the rounding of alpha (~1e-16 |alpha|) / h is
  // ~1e-11; one RK4 step of h has error (100 h)^5 ~ 1e-15. Tolerance: 1e-5 relative to
  // max(1, |alpha'|), far below any missing term (each term of alpha' is O(1) or larger).
  constexpr double h = 1e-5;
  constexpr double kFdRelTol = 1e-5;
  const model::Airframe a = testing::PaperAirframe();
  const control::DobDscGains g = control::DobDscGains::HaPark2022();
  const scenario::Scenario s = NoiseFreePaperScenario();
  const control::DobDscController controller(g, a);
  const sim::ClosedLoop loop(a, controller, s);
  for (std::uint64_t i = 0; i < 10; ++i) {
    const double t = 0.9 + 2.1 * static_cast<double>(i);
    const ErrorCoordinates c = RandomCoordinates(300 + i, 0.2);
    LoopState x;
    ASSERT_TRUE(StateFromErrors(g, a, c, s.reference.Sample(t), s.d.Value(t), s.tau_d.Value(t), &x));
    const PointRates jet = EvaluatePointRates(g, a, loop, t, x);
    const LoopState xp = Rk4(loop, t, x, h), xm = Rk4(loop, t, x, -h);
    const auto tp = TermsAt(g, a, xp, s.reference.Sample(t + h));
    const auto tm = TermsAt(g, a, xm, s.reference.Sample(t - h));
    const Eigen::Vector2d fd1 = (tp.alpha1 - tm.alpha1) / (2 * h);
    const Eigen::Vector3d fd2 = (tp.alpha2 - tm.alpha2) / (2 * h);
    ASSERT_GT(fd2.norm(), 1.0) << "a trivial alpha_2' would not test anything";
    EXPECT_LE((jet.alpha1_dot - fd1).norm(), kFdRelTol * std::max(1.0, fd1.norm()))
        << i << ": jet " << jet.alpha1_dot.transpose() << " fd " << fd1.transpose();
    EXPECT_LE((jet.alpha2_dot - fd2).norm(), kFdRelTol * std::max(1.0, fd2.norm()))
        << i << ": jet " << jet.alpha2_dot.transpose() << " fd " << fd2.transpose();
  }
}

TEST(ZetaBound, IsAttainedOnTheSet) {
  // Hover, constant d: zeta = g - d3 + dtilde3 - (k13 + gp3) e13 + gp3^2 e_pz is affine, so its
  // minimum over the ball and box is the closed form of ZetaLowerBound; build that point.
  model::Airframe a = testing::PaperAirframe();
  control::DobDscGains g = control::DobDscGains::HaPark2022();
  g.Gamma_p = {1.0, 1.0, 2.0};
  scenario::Scenario s;
  s.reference = scenario::Reference::Setpoint({0, 0, 1}, 0.3);
  s.d.axes[2].offset = 1.5;
  const double mu_2 = 0.08, r = std::sqrt(2 * mu_2);
  const double kk = g.K1[2] + g.Gamma_p[2], n = std::sqrt(1 + kk * kk);
  ErrorCoordinates c;
  c.d_tilde[2] = -r / n;
  c.e1[2] = r * kk / n;
  c.e_p[2] = -std::max(0.0, r / g.Gamma_p[2]);
  LoopState x;
  ASSERT_TRUE(StateFromErrors(g, a, c, s.reference.Sample(0), s.d.Value(0), s.tau_d.Value(0), &x));
  const double zeta = TermsAt(g, a, x, s.reference.Sample(0)).zeta;
  EXPECT_NEAR(zeta, ZetaLowerBound(g, a.g - 1.5, 0.0, mu_2), kRoundTripTol);
  EXPECT_NEAR(c.VT(), mu_2, kRoundTripTol);
}

}  // namespace
}  // namespace quadtune::certify
