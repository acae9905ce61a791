// Interval evidence: the outward-rounded Interval and the affine forms enclose exact results; the
// loop written in error coordinates is the loop that verify simulates; enclosures contain every
// value attained in the region; the hover problem is proved on interval evidence, and a
// planted problem whose sampled supremum misses the true one is caught.
#include "certify/interval.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "certify/affine.h"
#include "certify/dual.h"
#include "certify/enclosure.h"
#include "certify/flow.h"
#include "certify/lyapunov.h"
#include "certify/region.h"
#include "certify/suprema.h"
#include "certify/verify.h"
#include "common/errors.h"
#include "common/random.h"
#include "problem/problem.h"
#include "test_utils/paper_problem.h"

namespace quadtune::certify {
namespace {

double Uniform(std::uint64_t seed, std::uint64_t k, double lo, double hi) {
  return lo + (hi - lo) * UniformOpen(Mix64(SplitSeed(seed, k)));
}

/// A random interval of [-scale, scale] and a point inside it.
Interval RandomInterval(std::uint64_t seed, double scale) {
  const double a = Uniform(seed, 0, -scale, scale), b = Uniform(seed, 1, -scale, scale);
  return {std::min(a, b), std::max(a, b)};
}

bool Encloses(const Interval& I, long double exact) { return I.lo <= exact && exact <= I.hi; }

// Containment is exact (no tolerance): the long double reference errs by ~1e-19 relative, far
// inside the one-ulp (1.1e-16) outward step of every computed end.
TEST(Interval, OperationsEncloseTheExactResultAtEveryPointInside) {
  for (std::uint64_t i = 0; i < 2000; ++i) {
    const Interval A = RandomInterval(3 * i, 10.0), B = RandomInterval(3 * i + 1, 10.0);
    const long double a = Uniform(3 * i + 2, 0, A.lo, A.hi), b = Uniform(3 * i + 2, 1, B.lo, B.hi);
    EXPECT_TRUE(Encloses(A + B, a + b)) << i;
    EXPECT_TRUE(Encloses(A - B, a - b)) << i;
    EXPECT_TRUE(Encloses(A * B, a * b)) << i;
    if (!B.ContainsZero()) {
      EXPECT_TRUE(Encloses(A / B, a / b)) << i;
    }
    EXPECT_TRUE(Encloses(Square(A), a * a)) << i;
    EXPECT_TRUE(Encloses(sin(A), sinl(a))) << i;
    EXPECT_TRUE(Encloses(cos(A), cosl(a))) << i;
    EXPECT_TRUE(Encloses(atan(A), atanl(a))) << i;
    const Interval P(std::abs(A.lo), std::abs(A.lo) + A.Width());
    EXPECT_TRUE(Encloses(sqrt(P), sqrtl(std::abs(A.lo) + (a - A.lo)))) << i;
  }
}

TEST(Interval, SinAndCosReachTheirExtremaInsideAndDivisionByZeroIsEverything) {
  EXPECT_EQ(cos(Interval(-0.1, 0.2)).hi, 1.0);
  EXPECT_EQ(sin(Interval(1.5, 1.7)).hi, 1.0);
  EXPECT_EQ(cos(Interval(3.0, 3.3)).lo, -1.0);
  EXPECT_EQ(sin(Interval(-1.7, -1.5)).lo, -1.0);
  // Away from the extrema the ends are the (correctly rounded) values at the ends.
  const Interval s = sin(Interval(0.1, 0.2));
  EXPECT_LT(s.hi, 0.2);
  EXPECT_TRUE(Encloses(s, sinl(static_cast<long double>(0.1))));
  EXPECT_TRUE(Encloses(s, sinl(static_cast<long double>(0.2))));
  const Interval q = Interval(1.0) / Interval(-1.0, 1.0);
  EXPECT_TRUE(std::isinf(q.lo) && std::isinf(q.hi));
  EXPECT_FALSE(sqrt(Interval(-2.0, -1.0)).IsValid());
}

using A6 = Affine<6, 3>;  // 3 ball symbols, 3 box symbols

/// A point of the unit ball (3) times the box [-1, 1]^3.
void RandomSymbols(std::uint64_t i, double eps[6]) {
  double n = 0.0;
  for (int k = 0; k < 3; ++k) {
    eps[k] = Uniform(i, static_cast<std::uint64_t>(k), -1.0, 1.0);
    n += eps[k] * eps[k];
  }
  const double scale = Uniform(i, 9, 0.0, 1.0) / std::max(std::sqrt(n), 1e-12);
  for (int k = 0; k < 3; ++k) eps[k] *= scale;
  for (int k = 3; k < 6; ++k) eps[k] = Uniform(i, static_cast<std::uint64_t>(k), -1.0, 1.0);
}

template <typename T>
T TestFunction(const T x[6]) {
  using std::atan;
  using std::cos;
  using std::sin;
  using std::sqrt;
  return sin(x[0]) * x[1] / (T(1.0) + x[2] * x[2]) + sqrt(T(2.0) + x[3]) + atan(x[0] * x[4]) +
         cos(x[5] + x[1]) * x[2];
}

TEST(Affine, EnclosesAComposedFunctionOverTheBallAndTheBox) {
  A6 x[6];
  const double centre[6] = {0.3, -0.2, 0.1, 0.5, -1.0, 0.7},
               radius[6] = {0.4, 0.4, 0.4, 0.3, 0.2, 0.5};
  for (int k = 0; k < 6; ++k) {
    x[k] = A6(centre[k]);
    x[k].a[static_cast<std::size_t>(k)] = radius[k];
  }
  const Interval range = TestFunction<A6>(x).Range();
  ASSERT_TRUE(range.IsValid());
  double seen_lo = 1e300, seen_hi = -1e300;
  for (std::uint64_t i = 0; i < 20000; ++i) {
    double eps[6];
    RandomSymbols(i, eps);
    long double p[6];
    for (int k = 0; k < 6; ++k) p[k] = centre[k] + radius[k] * eps[k];
    const long double v = sinl(p[0]) * p[1] / (1.0L + p[2] * p[2]) + sqrtl(2.0L + p[3]) +
                          atanl(p[0] * p[4]) + cosl(p[5] + p[1]) * p[2];
    ASSERT_TRUE(Encloses(range, v)) << i << ": " << static_cast<double>(v);
    seen_lo = std::min(seen_lo, static_cast<double>(v));
    seen_hi = std::max(seen_hi, static_cast<double>(v));
  }
  // Not a trivial enclosure: within 3x of what the samples span.
  EXPECT_LT(range.Width(), 3.0 * (seen_hi - seen_lo));
}

/// Each error sum is raised by 2^-40 relative (affine.h), a handful of times along one
/// operation and its Range(): the known answers hold to 1e-11.
constexpr double kRaiseTol = 1e-11;

TEST(Affine, ProductOfOrthogonalBallSymbolsIsHalfTheProductOfNorms) {
  // x = eps_0, y = eps_1 over the unit ball: x y in [-1/2, 1/2] (at eps = (1, +-1)/sqrt 2); the
  // bounding box would give [-1, 1].
  A6 x(0.0), y(0.0);
  x.a[0] = 1.0;
  y.a[1] = 1.0;
  const Interval r = (x * y).Range();
  EXPECT_LE(r.hi, 0.5 + kRaiseTol);
  EXPECT_GE(r.lo, -0.5 - kRaiseTol);
  EXPECT_GE(r.hi, 0.5);
  EXPECT_LE(r.lo, -0.5);
  // The square of one: [0, 1] exactly up to rounding.
  const Interval s = (x * x).Range();
  EXPECT_LE(s.lo, 0.0);
  EXPECT_GE(s.lo, -kRaiseTol);
  EXPECT_GE(s.hi, 1.0);
  EXPECT_LE(s.hi, 1.0 + kRaiseTol);
}

/// A region point of a scenario at time t with coordinates c.
RegionPointT<double> PointOf(const scenario::Scenario& s, double t, const ErrorCoordinates& c) {
  RegionPointT<double> pt;
  const ErrorVector packed = c.Packed();
  for (int i = 0; i < kErrorDims; ++i) pt.c[static_cast<std::size_t>(i)] = packed[i];
  pt.e_p = c.e_p;
  const scenario::ReferenceSample r = s.reference.Sample(t);
  pt.r = r;
  pt.r.p.setZero();
  pt.d = s.d.Value(t);
  pt.tau_d = s.tau_d.Value(t);
  return pt;
}

ErrorCoordinates RandomCoordinates(std::uint64_t index, double scale) {
  ErrorVector v;
  for (int k = 0; k < kErrorDims; ++k) {
    v[k] = scale * StandardNormalAt(SplitSeed(17, index), static_cast<std::uint64_t>(k));
  }
  Eigen::Vector3d e_p;
  for (int k = 0; k < 3; ++k) {
    e_p[k] = scale * StandardNormalAt(SplitSeed(18, index), static_cast<std::uint64_t>(k));
  }
  return ErrorCoordinates::Unpack(v, e_p);
}

/// The error-coordinate form rearranges the same O(1..1e7) terms (Gamma_2^-1 = 1e7 in the
/// paper problem's alphabar_2'): agreement to 1e-9 relative of the largest rate leaves four
/// orders above double rounding and catches any wrong sign or term.
constexpr double kFormRelTol = 1e-9;

TEST(ErrorDynamics, StateAndRateAreTheSimulatedLoopsAtTheSameCoordinates) {
  const scenario::Scenario s = [] {
    scenario::Scenario p = testing::PaperScenario();
    p.noise = {};
    return p;
  }();
  const control::DobDscGains g = control::DobDscGains::HaPark2022();
  const model::Airframe a = testing::PaperAirframe();
  const control::DobDscController controller(g, a);
  const sim::ClosedLoop loop(a, controller, s);
  for (std::uint64_t i = 0; i < 50; ++i) {
    const double t = 0.37 * static_cast<double>(i);
    const ErrorCoordinates c = RandomCoordinates(i, 0.2);
    const ErrorDynamicsT<double> e = ErrorDynamicsAt<double>(g, a, PointOf(s, t, c));
    LoopState x;
    const scenario::ReferenceSample r = s.reference.Sample(t);
    ASSERT_TRUE(StateFromErrors(g, a, c, r, s.d.Value(t), s.tau_d.Value(t), &x)) << i;
    // Same state (p differs by p_r: the error form puts p_r at 0).
    LoopState xe(kLoopStates);
    for (int k = 0; k < kLoopStates; ++k) xe[k] = e.x[k];
    xe.segment<3>(0) += r.p;
    EXPECT_LE((xe - x).cwiseAbs().maxCoeff(), kFormRelTol * x.cwiseAbs().maxCoeff()) << i;
    // Same rate as the simulated closed loop.
    LoopState x_dot(kLoopStates);
    loop.Derivative(t, x, sim::NoiseSample{}, &x_dot, nullptr);
    double worst = 0.0;
    for (int k = 0; k < kLoopStates; ++k) worst = std::max(worst, std::abs(e.x_dot[k] - x_dot[k]));
    EXPECT_LE(worst, kFormRelTol * x_dot.cwiseAbs().maxCoeff()) << i;
  }
}

TEST(ErrorDynamics, RatesAreTheLawDifferentiatedAlongTheFlow) {
  const scenario::Scenario s = [] {
    scenario::Scenario p = testing::PaperScenario();
    p.noise = {};
    return p;
  }();
  const control::DobDscGains g = control::DobDscGains::HaPark2022();
  const model::Airframe a = testing::PaperAirframe();
  const control::DobDscController controller(g, a);
  const sim::ClosedLoop loop(a, controller, s);
  for (std::uint64_t i = 0; i < 50; ++i) {
    const double t = 0.53 * static_cast<double>(i);
    const ErrorCoordinates c = RandomCoordinates(100 + i, 0.2);
    LoopState x;
    ASSERT_TRUE(
        StateFromErrors(g, a, c, s.reference.Sample(t), s.d.Value(t), s.tau_d.Value(t), &x));
    const PointRates jet = EvaluatePointRates(g, a, loop, t, x);  // ceres::Jet on the law
    const RatesT<double> form = RatesAtT<double>(g, a, PointOf(s, t, c));
    ASSERT_GT(jet.alpha2_dot.norm(), 1.0) << "a trivial alpha_2' would not test anything";
    EXPECT_LE((form.alpha1_dot - jet.alpha1_dot).norm(),
              kFormRelTol * std::max(1.0, jet.alpha1_dot.norm()))
        << i;
    EXPECT_LE((form.alpha2_dot - jet.alpha2_dot).norm(),
              kFormRelTol * std::max(1.0, jet.alpha2_dot.norm()))
        << i;
    EXPECT_NEAR(form.psi, jet.psi, kFormRelTol * jet.psi) << i;
    EXPECT_NEAR(std::max(form.y_phi, form.y_theta), jet.y, kFormRelTol * jet.y) << i;
  }
}

VerifyInput Hover(double duration) {
  VerifyInput in =
      problem::VerifyInputOf(problem::LoadProblemFile("problems/hover_450_certified.yaml"));
  in.simulation.duration = duration;
  in.metrics.t_ss = duration / 2;
  return in;
}

TEST(Enclosure, ContainsEverySampledValueOfTheRegion) {
  VerifyInput in = Hover(0.01);
  for (double mu_2 : {1e-4, 5.4e-3, 2e-2}) {
    const CertifiedRegion region = RegionOf(in.gains, in.airframe, in.scenarios, mu_2);
    const ClassBounds bounds =
        ComputeClassBounds(in.airframe, in.scenarios, in.options, in.simulation);
    in.options.samples = 600;
    const Suprema s = SetSampledSuprema(
        in.gains, in.airframe, in.scenarios, bounds, mu_2, in.options, 1, &region);
    EnclosureOptions eo;
    eo.max_boxes = 40;
    const EnclosureResult e = EncloseSuprema(in.gains,
                                             in.airframe,
                                             region,
                                             s.beta_1.value,
                                             s.beta_2.value,
                                             s.psi_max.value,
                                             s.y_max.value,
                                             eo);
    EXPECT_GE(e.beta_1.upper, s.beta_1.value) << mu_2;
    EXPECT_GE(e.beta_2.upper, s.beta_2.value) << mu_2;
    EXPECT_GE(e.psi_max.upper, s.psi_max.value) << mu_2;
    EXPECT_GE(e.y_max.upper, s.y_max.value) << mu_2;
    // And not vacuous: within 2x of what the samples reach (the audit-level gaps are 1-25%).
    EXPECT_LT(e.beta_2.upper, 2.0 * s.beta_2.value) << mu_2;
    EXPECT_LT(e.psi_max.upper, 2.0 * s.psi_max.value) << mu_2;
  }
}

TEST(Enclosure, ContainsTheValuesOfAMovingReferenceAndItsDisturbances) {
  // The paper problem: a moving reference (p_r', p_r'', p_r''' and the disturbances span
  // boxes), at a small level where the set stays away from zeta = 0.
  VerifyInput in = problem::VerifyInputOf(problem::LoadProblemFile("problems/ha_park_2022.yaml"));
  const double mu_2 = 1e-4;
  const CertifiedRegion region = RegionOf(in.gains, in.airframe, in.scenarios, mu_2);
  EnclosureOptions eo;
  eo.max_boxes = 60;
  const EnclosureResult e = EncloseSuprema(in.gains, in.airframe, region, 0.0, 0.0, 0.0, 1.0, eo);
  ASSERT_TRUE(std::isfinite(e.beta_2.upper));
  const double r = std::sqrt(2.0 * mu_2);
  for (std::uint64_t i = 0; i < 3000; ++i) {
    ErrorVector c;
    for (int k = 0; k < kErrorDims; ++k)
      c[k] = Uniform(i, static_cast<std::uint64_t>(k), -1.0, 1.0);
    c *= r * Uniform(i, 99, 0.0, 1.0) / c.norm();
    Eigen::Vector3d e_p;
    for (int k = 0; k < 3; ++k) {
      e_p[k] = region.e_p_box[k] * Uniform(i, 30 + static_cast<std::uint64_t>(k), -1.0, 1.0);
    }
    double exo[kExoDims], q[4];
    for (int k = 0; k < kExoDims; ++k) {
      const ValueRange& v = region.exo[static_cast<std::size_t>(k)];
      exo[k] = Uniform(i, 40 + static_cast<std::uint64_t>(k), v.lo, v.hi);
    }
    ASSERT_TRUE(RegionPointQuantities(in.gains, in.airframe, c.data(), e_p, exo, q));
    ASSERT_LE(q[0], e.beta_1.upper) << i;
    ASSERT_LE(q[1], e.beta_2.upper) << i;
    ASSERT_LE(q[2], e.psi_max.upper) << i;
    ASSERT_LE(q[3], e.y_max.upper) << i;
  }
}

TEST(Region, HoldsEveryScenarioAndSaysWhenOneLeavesIt) {
  const VerifyInput in = Hover(0.01);
  CertifiedRegion region = RegionOf(in.gains, in.airframe, in.scenarios, 0.01);
  EXPECT_TRUE(region.Outside().empty());
  // d_x = 0.02 sin(0.1 t): the formula range is exactly [-0.02, 0.02] (outward-rounded).
  EXPECT_LE(region.exo[13].lo, -0.02);
  EXPECT_GE(region.exo[13].hi, 0.02);
  EXPECT_LT(region.exo[13].hi, 0.02 * (1 + 1e-12));
  region.exo[13].hi = 0.01;  // a region too narrow for the scenario's gusts
  const std::vector<std::string> out = region.Outside();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NE(out[0].find("d_x"), std::string::npos) << out[0];
}

TEST(VerifyInterval, HoverProblemIsProvedOnIntervalEvidence) {
  VerifyInput in = Hover(0.01);
  in.options.evidence = Evidence::kInterval;
  const Certificate c = Verify(in);
  ASSERT_EQ(c.verdict, "certified") << c.explanation;
  EXPECT_EQ(c.strength, "proved");
  ASSERT_TRUE(c.has_enclosure);
  // The proved constants are the upper ends, at least the attained values.
  EXPECT_EQ(c.constants.beta_2, c.enclosure.beta_2.upper);
  EXPECT_GE(c.enclosure.beta_2.upper, c.enclosure.beta_2.lower);
  EXPECT_NE(c.statement.find("PROVED"), std::string::npos);
  const CheckResult check = CheckCertificateJson(CertificateJson(c));
  EXPECT_TRUE(check.consistent) << (check.mismatches.empty() ? "" : check.mismatches[0]);
  // The paper's conditions are not a sound proof: paper mode never says "proved".
  in.options.mode = Mode::kPaper;
  const Certificate paper = Verify(in);
  EXPECT_NE(paper.strength, "proved");
  if (paper.verdict == "certified") {
    EXPECT_EQ(paper.strength, "paper_conditions");
  }
  nlohmann::json j = nlohmann::json::parse(CertificateJson(paper));
  if (paper.verdict == "certified") {
    j["claim"]["strength"] = "proved";
    EXPECT_FALSE(CheckCertificateJson(j.dump()).consistent);
  }
}

TEST(VerifyInterval, PlantedMissedPeakIsCaughtByIntervalsAndFlaggedOnSampledEvidence) {
  // A filter 3x slower than the certified one: the true beta_2 (~429 at this level) breaks
  // Gamma2* for every eps that keeps mu_0 < mu_2, but a weak search (a handful of samples, no
  // local maximisation) sees a far smaller beta_2 and would certify.
  VerifyInput in = Hover(0.01);
  in.gains.Gamma2 = Eigen::Vector3d::Constant(3e-7);
  in.simulation.step = 1e-7;
  in.options.samples = 4;
  in.options.local_starts = 0;
  in.options.evidence = Evidence::kSetSampled;
  const Certificate weak = Verify(in);
  EXPECT_NE(weak.verdict, "certified") << "a search that never converged must not certify";
  EXPECT_EQ(weak.strength, "none");
  bool flagged = false;
  for (const std::string& v : weak.violations)
    flagged = flagged || v.find("not converged") != std::string::npos;
  EXPECT_TRUE(flagged || weak.verdict == "not_certified");
  in.options.evidence = Evidence::kInterval;
  in.options.samples = 200;
  in.options.local_starts = 2;
  in.options.interval_boxes = 50;
  in.options.mu2_grid = 6;
  in.options.mu2_refine = 0;
  const Certificate proof = Verify(in);
  EXPECT_NE(proof.verdict, "certified") << proof.explanation;
  EXPECT_EQ(proof.strength, "none");
}

TEST(CheckCertificate, RejectsAScenarioOutsideItsRegionAndAStrengthTheEvidenceCannotGive) {
  VerifyInput in = Hover(0.01);
  in.options.samples = 300;
  const Certificate c = Verify(in);
  ASSERT_EQ(c.verdict, "certified") << c.explanation;
  EXPECT_EQ(c.strength, "sampled");
  const std::string text = CertificateJson(c);
  ASSERT_TRUE(CheckCertificateJson(text).consistent);
  nlohmann::json j = nlohmann::json::parse(text);
  j["region"]["values"]["d_x"][1] = 0.001;  // the gusts reach 0.02: the scenario leaves the region
  EXPECT_FALSE(CheckCertificateJson(j.dump()).consistent);
  j = nlohmann::json::parse(text);
  j["region"]["scenarios"][0]["e_p0_abs"][0] = 1.0;  // a start 1 m away, outside the e_p box
  EXPECT_FALSE(CheckCertificateJson(j.dump()).consistent);
  j = nlohmann::json::parse(text);
  j["claim"]["strength"] = "proved";  // sampled evidence cannot prove
  EXPECT_FALSE(CheckCertificateJson(j.dump()).consistent);
  j = nlohmann::json::parse(text);
  j["constants"]["beta_2"]["value"] = j["constants"]["beta_2"]["estimate"];  // margin dropped
  EXPECT_FALSE(CheckCertificateJson(j.dump()).consistent);
}

TEST(CheckCertificate, RejectsARefutationThatContradictsItsVerdictAndDuplicateKeys) {
  VerifyInput in = Hover(0.01);
  in.options.samples = 300;
  const Certificate c = Verify(in);
  ASSERT_EQ(c.verdict, "certified") << c.explanation;
  const std::string text = CertificateJson(c);
  nlohmann::json j = nlohmann::json::parse(text);
  // A run far above its V_T bound under a certified verdict, with no violation recorded.
  j["refutation"]["runs"][0]["max_V_T"] =
      10.0 * j["refutation"]["runs"][0]["V_T_bound"].get<double>();
  EXPECT_FALSE(CheckCertificateJson(j.dump()).consistent);
  j = nlohmann::json::parse(text);
  j["refutation"]["runs"][0]["status"] = "tilt_limit";  // a run that stopped, certified anyway
  EXPECT_FALSE(CheckCertificateJson(j.dump()).consistent);
  j = nlohmann::json::parse(text);
  j["refutation"]["checked"] = false;  // the conditions hold, so the runs must have been checked
  EXPECT_FALSE(CheckCertificateJson(j.dump()).consistent);
  // The same key twice: a reader sees the first, nlohmann would keep the last.
  std::string dup = text;
  const std::size_t at = dup.find("\"verdict\"");
  ASSERT_NE(at, std::string::npos);
  dup.insert(at, "\"verdict\": \"not_certified\",\n  ");
  EXPECT_THROW((void)CheckCertificateJson(dup), InputError);
}

}  // namespace
}  // namespace quadtune::certify
