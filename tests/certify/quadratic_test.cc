// The quadratic certificate: the 23 error-state rates are the simulated loop's coordinates
// differentiated along its flow; the linearisation is their Jacobian; the Lyapunov equation is
// solved to rounding; the verified eigenvalue bound and decay rate hold on known answers and
// refuse a planted non-Lyapunov N; the remainder bound encloses every sampled remainder; the
// hover at Gamma = 0.01 s is proved end to end, every simulated run stays inside what is
// proved, and check-certificate catches planted faults in the certificate.
#include "certify/quadratic.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "certify/flow.h"
#include "common/errors.h"
#include "common/random.h"
#include "problem/problem.h"
#include "sim/closed_loop.h"
#include "test_utils/paper_problem.h"

namespace quadtune::certify {
namespace {

using ZVec = Eigen::Matrix<double, kQuadStates, 1>;

double Uniform(std::uint64_t seed, std::uint64_t k, double lo, double hi) {
  return lo + (hi - lo) * UniformOpen(Mix64(SplitSeed(seed, k)));
}

RegionPointT<double> PointAt(const ZVec& z, const scenario::ReferenceSample& r0,
                             const Eigen::Vector3d& d, const Eigen::Vector3d& tau_d) {
  RegionPointT<double> pt;
  pt.e_p = z.head<3>();
  for (int i = 0; i < kPointErrorDims; ++i) pt.c[static_cast<std::size_t>(i)] = z[3 + i];
  pt.r = r0;
  pt.r.p.setZero();
  pt.d = d;
  pt.tau_d = tau_d;
  return pt;
}

// Central differences with h = 1e-6 s: truncation ~h^2 |z'''| (1/Gamma ~ 1e2 per derivative on
// O(0.1) states: ~1e-7) and cancellation ~1e-16 |z| / h ~ 1e-10 per term of O(1e2); 1e-6
// relative to the largest rate is above both and far below any wrong term (O(1) relative).
constexpr double kFdStep = 1e-6;
constexpr double kFdRelTol = 1e-6;

TEST(ErrorRates, AreTheSimulatedCoordinatesDifferentiatedAlongTheFlow) {
  const scenario::Scenario s = [] {
    scenario::Scenario p = testing::PaperScenario();
    p.noise = {};
    return p;
  }();
  const control::DobDscGains g = control::DobDscGains::HaPark2022();
  const model::Airframe a = testing::PaperAirframe();
  const control::DobDscController controller(g, a);
  const sim::ClosedLoop loop(a, controller, s);
  for (std::uint64_t i = 0; i < 30; ++i) {
    const double t = 0.41 * static_cast<double>(i) + 0.1;
    ErrorVector v;
    for (int k = 0; k < kErrorDims; ++k) v[k] = 0.2 * StandardNormalAt(SplitSeed(31, i), k);
    const Eigen::Vector3d e_p(0.1 * StandardNormalAt(SplitSeed(32, i), 0),
                              0.1 * StandardNormalAt(SplitSeed(32, i), 1),
                              0.1 * StandardNormalAt(SplitSeed(32, i), 2));
    const ErrorCoordinates c = ErrorCoordinates::Unpack(v, e_p);
    LoopState x;
    ASSERT_TRUE(StateFromErrors(g, a, c, s.reference.Sample(t), s.d.Value(t), s.tau_d.Value(t), &x));
    LoopState x_dot(x.size());
    loop.Derivative(t, x, sim::NoiseSample{}, &x_dot, nullptr);
    auto z_at = [&](double dt) {
      const LoopState xs = x + dt * x_dot;
      return ErrorStateOf(g, a, xs, s.reference.Sample(t + dt), s.d.Value(t + dt),
                          s.tau_d.Value(t + dt));
    };
    const ZVec fd = (z_at(kFdStep) - z_at(-kFdStep)) / (2.0 * kFdStep);
    const ZVec z = z_at(0.0);
    const ErrorStateT<double> form =
        ErrorRatesAtT<double>(g, a, PointAt(z, s.reference.Sample(t), s.d.Value(t), s.tau_d.Value(t)),
                              s.d.Derivative(t), s.tau_d.Derivative(t));
    ASSERT_GT(form.cwiseAbs().maxCoeff(), 1.0) << "a trivial z' would not test anything";
    EXPECT_LE((form - fd).cwiseAbs().maxCoeff(), kFdRelTol * fd.cwiseAbs().maxCoeff()) << i;
  }
}

// Forward mode is exact to rounding; central differences of the rates with step 1e-7 err by
// ~h^2 |f'''| ~ 1e-14 x O(1e4) and ~1e-16 |f| / h ~ 1e-9 on entries of O(1e2): 1e-6 absolute.
constexpr double kJacobianTol = 1e-6;

TEST(Linearisation, IsTheJacobianOfTheRatesAtZeroError) {
  const problem::Problem p = problem::LoadProblemFile("problems/circle_450_practical.yaml");
  const CertifiedRegion region = RegionOf(p.controller.dob_dsc, p.airframe, p.scenarios, 1.0);
  std::array<double, kExoDims> w{};
  for (int i = 0; i < kExoDims; ++i) {
    const auto u = static_cast<std::size_t>(i);
    w[u] = region.exo[u].hi;  // a corner, not the centre: a point with reference and disturbance
  }
  const std::array<double, kRateDims> rates = {0.002, -0.001, 0.0, 0.001, 0.0, 0.0};
  const Eigen::MatrixXd A = LinearisedErrorDynamics(p.controller.dob_dsc, p.airframe, w, rates);
  const control::DobDscGains& g = p.controller.dob_dsc;
  auto rates_at = [&](const ZVec& z) {
    RegionPointT<double> pt;
    pt.e_p = z.head<3>();
    for (int i = 0; i < kPointErrorDims; ++i) pt.c[static_cast<std::size_t>(i)] = z[3 + i];
    pt.r.v = Eigen::Vector3d(w[0], w[1], w[2]);
    pt.r.a = Eigen::Vector3d(w[3], w[4], w[5]);
    pt.r.j = Eigen::Vector3d(w[6], w[7], w[8]);
    pt.r.psi = w[9];
    pt.r.psi_dot = w[10];
    pt.r.psi_ddot = w[11];
    pt.r.psi_dddot = w[12];
    pt.d = Eigen::Vector3d(w[13], w[14], w[15]);
    pt.tau_d = Eigen::Vector3d(w[16], w[17], w[18]);
    return ErrorStateT<double>(ErrorRatesAtT<double>(g, p.airframe, pt,
                                                     Eigen::Vector3d(rates[0], rates[1], rates[2]),
                                                     Eigen::Vector3d(rates[3], rates[4], rates[5])));
  };
  constexpr double h = 1e-7;
  double worst = 0.0;
  for (int j = 0; j < kQuadStates; ++j) {
    ZVec e = ZVec::Zero();
    e[j] = h;
    const ZVec col = (rates_at(e) - rates_at(-e)) / (2.0 * h);
    worst = std::max(worst, (col - A.col(j)).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, kJacobianTol);
  EXPECT_GT(A.cwiseAbs().maxCoeff(), 10.0);  // 1/Gamma = 100 is in it
}

// Bartels-Stewart on the complex Schur form: backward stable, residual ~n u |A| |P| ~ 1e-14
// relative here; 1e-10 leaves four orders.
constexpr double kLyapunovResidualTol = 1e-10;

TEST(Lyapunov, EquationIsSolvedToRoundingAndScalarCaseIsExact) {
  Eigen::MatrixXd A(kQuadStates, kQuadStates);
  for (int i = 0; i < kQuadStates; ++i) {
    for (int j = 0; j < kQuadStates; ++j) A(i, j) = 0.3 * Uniform(5, 100 * i + j, -1.0, 1.0);
    A(i, i) -= 2.0 + 0.1 * i;
  }
  const Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  ASSERT_LT(es.eigenvalues().real().maxCoeff(), 0.0);
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(kQuadStates, kQuadStates);
  const Eigen::MatrixXd P = SolveLyapunov(A, Q);
  EXPECT_LE((A.transpose() * P + P * A + Q).norm(), kLyapunovResidualTol * Q.norm());
  // A = -a I, alpha: P = I / (2 (a - alpha)), N A N^-1 = A, so lambda = 2 a exactly, up to
  // the proof's shift of theta (1e-12 of the spectral scale on its first try) and outward
  // rounding: 1e-11 relative.
  const double a = 1.7, alpha = 0.6;
  const QuadraticLyapunov q = BuildLyapunov(-a * Q, alpha);
  EXPECT_NEAR(q.N(0, 0), 1.0 / std::sqrt(2.0 * (a - alpha)), 1e-14);
  EXPECT_NEAR(q.lambda, 2.0 * a, 2.0 * a * 1e-11);
  EXPECT_LE(q.lambda, 2.0 * a);  // a proved lower bound of the decay rate never exceeds it
  EXPECT_LT(q.rho, 1e-14);
  // The random A: the proved decay is at least 2 alpha (Q = I adds to it) and at most twice the
  // slowest mode's rate.
  const double abscissa = es.eigenvalues().real().maxCoeff();
  const QuadraticLyapunov r = BuildLyapunov(A, -0.5 * abscissa);
  EXPECT_GE(r.lambda, -abscissa);
  EXPECT_LE(r.lambda, -2.0 * abscissa);
}

TEST(Lyapunov, PlantedNonLyapunovMatrixIsNotProved) {
  // A is Hurwitz (eigenvalues -1, -1) but |x|^2 is not a Lyapunov function of it: sym(A) has
  // the eigenvalue 4. With N = I the proof must fail; with the solved N it holds.
  Eigen::MatrixXd A(2, 2);
  A << -1.0, 10.0, 0.0, -1.0;
  QuadraticLyapunov planted;
  planted.A = A;
  planted.N = Eigen::MatrixXd::Identity(2, 2);
  planted.M = Eigen::MatrixXd::Identity(2, 2);
  ProveLinearPart(&planted);
  EXPECT_LE(planted.lambda, 0.0);
  const QuadraticLyapunov solved = BuildLyapunov(A, 0.1);
  EXPECT_GT(solved.lambda, 0.2);
  // An M that is not N^-1 (a planted 10% error) gives an infinite or large rho, never a
  // small one.
  QuadraticLyapunov wrong_inverse = solved;
  wrong_inverse.M *= 1.1;
  ProveLinearPart(&wrong_inverse);
  EXPECT_TRUE(!std::isfinite(wrong_inverse.rho) || wrong_inverse.rho > 0.05 * solved.M.norm());
}

TEST(Lyapunov, ProvedLambdaMaxIsAnUpperBoundCloseToTheTruth) {
  for (int n : {2, 5, 23}) {
    Eigen::MatrixXd X(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) X(i, j) = Uniform(7, 1000 * n + 40 * i + j, -1.0, 1.0);
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(X);
    const Eigen::MatrixXd Q = qr.householderQ();
    Eigen::VectorXd lam(n);
    for (int i = 0; i < n; ++i) lam[i] = -3.0 + 0.25 * i;  // known spectrum, top -3 + 0.25 (n-1)
    const Eigen::MatrixXd S = Q * lam.asDiagonal() * Q.transpose();
    const double top = lam.maxCoeff();
    const double proved = ProvedLambdaMax(S, S);
    // Upper bound, and close: the shift tau * scale (>= 1e-12 relative) plus rounding.
    EXPECT_GE(proved, top) << n;
    EXPECT_LE(proved, top + 1e-9 * lam.cwiseAbs().maxCoeff()) << n;
    // A radius of 1e-3 on every entry: still above the truth, by at most |rad|_F + shift.
    const Eigen::MatrixXd rad = Eigen::MatrixXd::Constant(n, n, 1e-3);
    const double wide = ProvedLambdaMax(S - rad, S + rad);
    EXPECT_GE(wide, top) << n;
    EXPECT_LE(wide, top + 1e-3 * n + 1e-9 * 10.0) << n;
  }
}

/// The hover problem's exogenous box and linearisation, and a Lyapunov function of it.
struct HoverSetup {
  problem::Problem p = problem::LoadProblemFile("problems/hover_450_practical.yaml");
  ExogenousBox W;
  std::array<double, kExoDims> w_c{};
  QuadraticLyapunov q;
  HoverSetup() {
    const CertifiedRegion region = RegionOf(p.controller.dob_dsc, p.airframe, p.scenarios, 1.0);
    W.values = region.exo;
    W.rates = DisturbanceRateRanges(p.scenarios);
    for (int i = 0; i < kExoDims; ++i) {
      const auto u = static_cast<std::size_t>(i);
      w_c[u] = (W.values[u].lo + W.values[u].hi) / 2.0;
    }
    const Eigen::MatrixXd A = LinearisedErrorDynamics(p.controller.dob_dsc, p.airframe, w_c, {});
    q = BuildLyapunov(A, 0.9);
  }
};

TEST(Remainder, BoundEnclosesEverySampledRemainderOfTheLevelSetAndTheBox) {
  const HoverSetup h;
  ASSERT_GT(h.q.lambda, 0.0);
  // The gust box of the problem: d in +-0.02, tau_d in +-0.01, their rates in +-0.002.
  EXPECT_NEAR(h.W.values[13].hi, 0.02, 1e-15);
  EXPECT_NEAR(h.W.rates[0].hi, 0.002, 1e-15);
  for (double s : {1e-8, 1e-5, 1e-3}) {
    const RemainderBound b =
        BoundRemainder(h.p.controller.dob_dsc, h.p.airframe, h.q, h.W, s, 8);
    ASSERT_TRUE(std::isfinite(b.G)) << s;
    double worst = 0.0;
    for (std::uint64_t k = 0; k < 3000; ++k) {
      ZVec y;
      for (int i = 0; i < kQuadStates; ++i) y[i] = StandardNormalAt(SplitSeed(41, k), i);
      // On the sphere for two thirds of the points, inside for the rest.
      const double radius = std::sqrt(s) * (k % 3 == 0 ? Uniform(42, k, 0.0, 1.0) : 1.0);
      y *= radius / y.norm();
      const ZVec z = h.q.M * y;
      std::array<double, kExoDims> w = h.w_c;
      std::array<double, kRateDims> r{};
      for (int i = 0; i < kExoDims; ++i) {
        const auto u = static_cast<std::size_t>(i);
        w[u] = Uniform(43, 100 * k + i, h.W.values[u].lo, h.W.values[u].hi);
      }
      for (int i = 0; i < kRateDims; ++i) {
        const auto u = static_cast<std::size_t>(i);
        r[u] = k % 2 == 0 ? (i % 2 == 0 ? h.W.rates[u].hi : h.W.rates[u].lo)
                          : Uniform(44, 10 * k + i, h.W.rates[u].lo, h.W.rates[u].hi);
      }
      worst = std::max(worst, RemainderAt(h.p.controller.dob_dsc, h.p.airframe, h.q, z, w, r));
    }
    EXPECT_LE(worst, b.G) << s;
    // Sharpness guard where the forcing of the box dominates (s <= 1e-5; above, the quadratic
    // remainder's worst direction in 23 dimensions is rarely sampled): the bound was measured
    // within 1.6x of the sampled maximum; 4x would mean the arithmetic lost its correlations
    // (a regression of precision, not of soundness).
    if (s <= 1e-5) {
      EXPECT_LE(b.G, 4.0 * worst) << s;
    }
  }
}

TEST(Remainder, PlantedLevelTooLargeIsNotInvariant) {
  const HoverSetup h;
  // The remainder grows like s, lambda sqrt(s) like sqrt(s): above ~1e-2 no level is invariant
  // (and above ~1 zeta may vanish: unbounded).
  for (double s : {1e-2, 1e-1}) {
    const RemainderBound b =
        BoundRemainder(h.p.controller.dob_dsc, h.p.airframe, h.q, h.W, s, 8);
    EXPECT_GE(2.0 * b.G, h.q.lambda * std::sqrt(s)) << s;
  }
  const RemainderBound huge =
      BoundRemainder(h.p.controller.dob_dsc, h.p.airframe, h.q, h.W, 1e3, 4);
  EXPECT_FALSE(std::isfinite(huge.G));
  EXPECT_TRUE(huge.zeta_may_vanish);
}

TEST(QuadraticVerify, HoverAtTenMillisecondFiltersIsProvedAndNoRunLeavesIt) {
  // One end-to-end run of the hover: about 11 s (more under a parallel ctest), almost all of it the search for N.
  const problem::Problem p = problem::LoadProblemFile("problems/hover_450_practical.yaml");
  const QuadraticCertificate c = VerifyQuadratic(problem::VerifyInputOf(p), QuadraticOptions{});
  ASSERT_EQ(c.verdict, "certified") << QuadraticSummary(c);
  EXPECT_EQ(c.strength, "proved");
  EXPECT_TRUE(c.violations.empty());
  EXPECT_TRUE(c.uncovered.empty());
  ASSERT_EQ(c.starts.size(), 1u);
  EXPECT_LE(c.starts[0].second, c.level);
  EXPECT_FALSE(c.shells.empty());
  EXPECT_LT(c.ultimate_level, c.level);
  EXPECT_GT(c.time_to_ultimate, 0.0);
  for (int i = 0; i < 3; ++i) EXPECT_LE(c.e_p_ultimate_bound[i], c.e_p_bound[i]);
  // The start is 1 cm off in x: the transient bound must allow it.
  EXPECT_GE(c.e_p_bound[0], 0.01);
  ASSERT_EQ(c.runs.size(), 1u);
  const QuadraticRun& r = c.runs[0];
  EXPECT_TRUE(r.ok);
  EXPECT_LE(r.max_V, c.level);
  for (int i = 0; i < 3; ++i) EXPECT_LE(r.max_e_p_axis[i], c.e_p_bound[i]);
  // Each shell's inequality, re-checked here in plain doubles with the recorded numbers.
  for (const ShellStep& s : c.shells) {
    EXPECT_LT(s.next, s.level);
    EXPECT_GT(c.lyap.lambda * std::sqrt(s.next), 2.0 * s.G);
  }
  // Its certificate checks (one run of the search serves both: it takes ~11 s).
  const CheckResult ok = CheckQuadraticCertificateJson(QuadraticCertificateJson(c));
  ASSERT_TRUE(ok.consistent) << (ok.mismatches.empty() ? "" : ok.mismatches[0]);
  EXPECT_EQ(ok.verdict, "certified");
}

/// The committed certificate of the hover (tests/data/quadratic, written by
/// `quadtune verify problems/hover_450_practical.yaml --theorem quadratic`; also a fuzz seed).
std::string CommittedHoverCertificate() {
  std::ifstream in("tests/data/quadratic/hover_450_practical_certificate.json");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(QuadraticCheck, CommittedCertificateIsConsistentAndPlantedFaultsAreCaught) {
  const std::string text = CommittedHoverCertificate();
  ASSERT_FALSE(text.empty());
  const CheckResult ok = CheckQuadraticCertificateJson(text);
  ASSERT_TRUE(ok.consistent) << (ok.mismatches.empty() ? "" : ok.mismatches[0]);
  EXPECT_EQ(ok.verdict, "certified");
  // The generic checker dispatches on "theorem".
  EXPECT_TRUE(CheckCertificateJson(text).consistent);
  const nlohmann::json j = nlohmann::json::parse(text);
  auto fails = [](const nlohmann::json& t) { return !CheckQuadraticCertificateJson(t.dump()).consistent; };
  {
    nlohmann::json t = j;  // a key quadtune does not write (issue 16), deep in a list
    t["refutation"]["runs"][0]["proved_by_hand"] = true;
    const CheckResult r = CheckQuadraticCertificateJson(t.dump());
    ASSERT_FALSE(r.consistent);
    EXPECT_EQ(r.mismatches.front().rfind("refutation.runs[].proved_by_hand: unknown key", 0), 0u)
        << r.mismatches.front();
  }
  {
    nlohmann::json t = j;  // a level 100 times larger: not invariant with the recorded G
    t["level"] = j["level"].get<double>() * 100.0;
    EXPECT_TRUE(fails(t));
  }
  {
    nlohmann::json t = j;  // N perturbed: the recorded lambda is no longer what N proves
    t["lyapunov"]["N"][0][0] = j["lyapunov"]["N"][0][0].get<double>() * 1.5;
    EXPECT_TRUE(fails(t));
  }
  {
    nlohmann::json t = j;  // a shell that claims to fall further than its G allows
    t["shells"][0]["next"] = j["shells"][0]["next"].get<double>() * 1e-6;
    EXPECT_TRUE(fails(t));
  }
  {
    nlohmann::json t = j;  // a tighter ultimate bound than the shells give
    t["e_p_ultimate_bound"][0] = j["e_p_ultimate_bound"][0].get<double>() / 2.0;
    EXPECT_TRUE(fails(t));
  }
  {
    nlohmann::json t = j;  // a violation recorded but the verdict kept
    t["refutation"]["violations"].push_back("planted");
    EXPECT_TRUE(fails(t));
  }
  {
    nlohmann::json t = j;  // a start outside the level
    t["starts"][0]["V0"] = j["level"].get<double>() * 2.0;
    EXPECT_TRUE(fails(t));
  }
  {
    nlohmann::json t = j;  // a start whose recorded V0 is below what its z0 gives
    t["starts"][0]["V0"] = j["starts"][0]["V0"].get<double>() / 2.0;
    EXPECT_TRUE(fails(t));
  }
  {
    nlohmann::json t = j;  // the statement a reader sees, claiming a tighter bound
    std::string claim = j["statement"].get<std::string>();
    claim.replace(claim.find("enters"), 6, "enters (0.1 mm)");
    t["statement"] = claim;
    EXPECT_TRUE(fails(t));
  }
  {
    nlohmann::json t = j;  // a shell that starts below the level the previous one delivers
    ASSERT_GE(j["shells"].size(), 2u);
    t["shells"][1]["level"] = j["shells"][0]["next"].get<double>() * 0.999;
    EXPECT_TRUE(fails(t));
  }
  nlohmann::json bad = j;
  bad["lyapunov"]["A"] = "x";
  EXPECT_THROW((void)CheckQuadraticCertificateJson(bad.dump()), InputError);
}

TEST(QuadraticVerify, AJumpingDisturbanceIsNotCertifiedWithItsReason) {
  problem::Problem p = problem::LoadProblemFile("problems/hover_450_practical.yaml");
  scenario::StepTerm jump;
  jump.time = 1.0;
  jump.rise_time = 0.0;
  jump.value = Eigen::Vector3d(0.1, 0.0, 0.0);
  p.scenarios[0].d.steps.push_back(jump);
  VerifyInput in = problem::VerifyInputOf(p);
  in.simulation.duration = 2.0;
  const QuadraticCertificate c = VerifyQuadratic(in, QuadraticOptions{});
  EXPECT_EQ(c.verdict, "not_certified");
  EXPECT_NE(c.explanation.find("jumps"), std::string::npos) << c.explanation;
  EXPECT_TRUE(std::isinf(c.box.rates[0].hi));
}

TEST(QuadraticVerify, BadOptionsAreInputErrors) {
  const problem::Problem p = problem::LoadProblemFile("problems/hover_450_practical.yaml");
  QuadraticOptions o;
  o.kappa = 1.0;
  EXPECT_THROW((void)VerifyQuadratic(problem::VerifyInputOf(p), o), InputError);
  o = QuadraticOptions{};
  o.decay_fraction = 1.0;
  EXPECT_THROW((void)VerifyQuadratic(problem::VerifyInputOf(p), o), InputError);
}

}  // namespace
}  // namespace quadtune::certify
