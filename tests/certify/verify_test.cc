// End to end: bad input, the paper problem's verdict, the certified problem, determinism over
// thread counts, check-certificate, and refutation catching a false declared bound.
#include "certify/verify.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/errors.h"
#include "problem/problem.h"

namespace quadtune::certify {
namespace {

VerifyInput FromProblem(const std::string& file) {
  const problem::Problem p = problem::LoadProblemFile(file);
  return problem::VerifyInputOf(p);
}

/// The certified problem with a shorter horizon (its 1e-7 s RK4 step makes every 0.01 s of
/// flight 1e5 steps) and fewer set samples, to keep the test fast.
VerifyInput ShortHover(double duration, int samples) {
  VerifyInput in = FromProblem("problems/hover_450_certified.yaml");
  in.simulation.duration = duration;
  in.metrics.t_ss = duration / 2;
  in.options.samples = samples;
  return in;
}

TEST(Verify, SignFlipsZerosAndNaNInGainsAreBadInput) {
  VerifyInput base = ShortHover(0.01, 10);
  for (int which = 0; which < 3; ++which) {
    VerifyInput in = base;
    const double bad[3] = {-2.0, 0.0, std::nan("")};
    in.gains.K2[1] = bad[which];
    EXPECT_THROW((void)Verify(in), InputError) << which;
    in = base;
    in.gains.Gamma2[0] = bad[which];
    EXPECT_THROW((void)Verify(in), InputError) << which;
    in = base;
    in.gains.eps2 = bad[which];
    EXPECT_THROW((void)Verify(in), InputError) << which;
  }
}

TEST(Verify, PaperProblemIsNotCertifiedBecauseOfTheTorqueDisturbance) {
  VerifyInput in = FromProblem("problems/ha_park_2022.yaml");
  in.simulation.duration = 5.0;  // the verdict does not depend on the horizon
  in.metrics.t_ss = 2.0;
  for (Mode mode : {Mode::kStrict, Mode::kPaper}) {
    for (Evidence ev : {Evidence::kSetSampled, Evidence::kTrajectory}) {
      in.options.mode = mode;
      in.options.evidence = ev;
      const Certificate c = Verify(in);
      EXPECT_EQ(c.verdict, "not_certified");
      // delta_tau = || (1/sqrt3) [8 pi/Jxx, pi/Jyy, 4 pi/Jzz] || from the formulas, ~186.
      const double k = 1.0 / std::sqrt(3.0), pi = std::numbers::pi;
      const double expected = k * Eigen::Vector3d(8 * pi / 0.082, pi / 0.0845, 4 * pi / 0.1377).norm();
      EXPECT_NEAR(c.bounds.delta_tau.value, expected, 1e-12 * expected);
      EXPECT_NEAR(c.bounds.delta_tau.value, 186.0, 0.5);
      EXPECT_EQ(c.bounds.delta_tau.evidence, "formula");
      EXPECT_EQ(c.bounds.delta_d.value, 0.0);  // constant d
      ASSERT_NE(c.theorem.FirstFailure(), nullptr);
      EXPECT_EQ(c.theorem.FirstFailure()->name, "zeta_positive_on_set");
      EXPECT_NE(c.explanation.find("no mu_2 keeps the tilt below 90 degrees"), std::string::npos)
          << c.explanation;
      EXPECT_EQ(c.theorem.dominant_c1_term, "delta_tau^2/2");
    }
  }
}

TEST(Verify, HoverProblemIsCertifiedInStrictModeAndSimulationAgrees) {
  const Certificate c = Verify(ShortHover(0.05, 1000));
  EXPECT_EQ(c.verdict, "certified") << c.explanation;
  EXPECT_TRUE(c.violations.empty());
  EXPECT_TRUE(c.theorem.all_hold);
  EXPECT_LT(c.theorem.mu_0, c.constants.mu_2);
  EXPECT_LE(c.V_T0, c.constants.mu_2);
  ASSERT_EQ(c.runs.size(), 1u);
  EXPECT_EQ(c.runs[0].status, "ok");
  EXPECT_LE(c.runs[0].max_V_T, std::max(c.runs[0].V_T0, c.constants.mu_2));
  EXPECT_LT(c.runs[0].steady_error_max, c.theorem.position_bound);
  EXPECT_EQ(c.suprema.beta_2.evidence, "set-sampled");
  EXPECT_EQ(c.suprema.beta_2.found_by, "local_max");  // the local search improves on the samples
  EXPECT_GT(c.suprema.beta_2.samples, 1000);
}

TEST(Verify, SameCertificateBytesForOneAndTwoThreads) {
  VerifyInput in = ShortHover(0.02, 400);
  in.threads = 1;
  const std::string one = CertificateJson(Verify(in));
  in.threads = 2;
  const std::string two = CertificateJson(Verify(in));
  EXPECT_EQ(one, two);
}

TEST(Verify, ARotorPlantIsCertifiedAsTheIdealPlantTheTheoremIsAbout) {
  // Theorem 1 covers the paper's plant only: an airframe that declares the rotor chain (here
  // with a motor lag, whose rotor-speed states the certifier's 23-state loop does not have) gets
  // the certificate of the ideal plant, byte for byte.
  VerifyInput in = ShortHover(0.02, 400);
  const std::string ideal = CertificateJson(Verify(in));
  in.airframe.layout = model::RotorLayout::kQuadX;
  in.airframe.motor_time_constant = 0.02;
  in.airframe.actuation.model = model::ActuationModel::kRotors;
  EXPECT_EQ(CertificateJson(Verify(in)), ideal);
}

// Found by the certificate fuzzer (tests/fuzz): a number beyond double (1e400) made
// nlohmann::json throw out_of_range, which escaped CheckCertificateJson as a non-InputError.
TEST(CheckCertificate, NumberBeyondDoubleIsNotACertificate) {
  for (const char* text : {"1e400", "{\"verdict\": 1e400}", "[-1e999]"}) {
    EXPECT_THROW((void)CheckCertificateJson(text), InputError) << text;
  }
}

TEST(CheckCertificate, AcceptsAFreshCertificateAndRejectsATamperedConstant) {
  const std::string text = CertificateJson(Verify(ShortHover(0.02, 400)));
  const CheckResult ok = CheckCertificateJson(text);
  EXPECT_TRUE(ok.consistent);
  EXPECT_EQ(ok.verdict, "certified");
  nlohmann::json j = nlohmann::json::parse(text);
  j["constants"]["beta_2"]["value"] = j["constants"]["beta_2"]["value"].get<double>() * 1.5;
  const CheckResult bad = CheckCertificateJson(j.dump());
  EXPECT_FALSE(bad.consistent);
  bool names_gamma2 = false;
  for (const std::string& m : bad.mismatches) names_gamma2 |= m.find("conditions[7]") == 0;
  EXPECT_TRUE(names_gamma2) << (bad.mismatches.empty() ? "" : bad.mismatches.front());
  nlohmann::json missing = nlohmann::json::parse(text);
  missing.erase("c0");
  EXPECT_THROW((void)CheckCertificateJson(missing.dump()), InputError);
  EXPECT_THROW((void)CheckCertificateJson("{not json"), InputError);
}

// Issue 16: check-certificate refuses what quadtune does not write, at any depth, and names
// each unknown key once (the schema is generated from the writer, so every key a fresh
// certificate has is known).
TEST(CheckCertificate, UnknownKeysAreRefusedAndNamedOnce) {
  const std::string text = CertificateJson(Verify(ShortHover(0.02, 400)));
  ASSERT_TRUE(CheckCertificateJson(text).consistent);
  auto names = [](const CheckResult& r, const std::string& key) {
    int n = 0;
    for (const std::string& m : r.mismatches) n += m.rfind(key + ": unknown key", 0) == 0;
    return n;
  };
  nlohmann::json top = nlohmann::json::parse(text);
  top["verified_by"] = "someone";
  const CheckResult r1 = CheckCertificateJson(top.dump());
  EXPECT_FALSE(r1.consistent);
  EXPECT_EQ(names(r1, "verified_by"), 1);
  nlohmann::json deep = nlohmann::json::parse(text);
  deep["constants"]["beta_1"]["certified_by_hand"] = true;
  deep["refutation"]["runs"][0]["max_e_p"] = 0.0;
  const CheckResult r2 = CheckCertificateJson(deep.dump());
  EXPECT_EQ(names(r2, "constants.beta_1.certified_by_hand"), 1);
  EXPECT_EQ(names(r2, "refutation.runs[].max_e_p"), 1);
  // An unknown object is named once, not each key inside it.
  nlohmann::json nested = nlohmann::json::parse(text);
  nested["extra"] = {{"a", 1}, {"b", {{"c", 2}}}};
  const CheckResult r3 = CheckCertificateJson(nested.dump());
  EXPECT_EQ(names(r3, "extra"), 1);
  EXPECT_EQ(names(r3, "extra.a"), 0);
}

// Issue 16: a certified run whose steady error exceeds the time-free envelope
// max(||e_p(0)||, sqrt(2 max(V_T0, mu_0)) / min Gamma_p) contradicts the verdict; one just
// inside it does not; and a run of a scenario outside the region is named.
TEST(CheckCertificate, SteadyErrorAboveTheEnvelopeOfACertifiedRunIsInconsistent) {
  const VerifyInput in = ShortHover(0.02, 400);
  const Certificate c = Verify(in);
  ASSERT_EQ(c.verdict, "certified");
  const std::string text = CertificateJson(c);
  const double mu0 = c.theorem.mu_0;
  const double envelope =
      std::max(c.region.scenarios[0].e_p0_abs.norm(),
               std::sqrt(2.0 * std::max(c.runs[0].V_T0, mu0)) / in.gains.Gamma_p.minCoeff());
  ASSERT_LT(c.runs[0].steady_error_max, envelope);  // the real run is inside
  auto with_steady = [&](double v) {
    nlohmann::json j = nlohmann::json::parse(text);
    j["refutation"]["runs"][0]["steady_error_max"] = v;
    return CheckCertificateJson(j.dump());
  };
  // 1e-3 relative: three orders above the checker's slack (kRefutationRelTol = 1e-6), three
  // below any real breach.
  EXPECT_TRUE(with_steady(envelope * (1.0 - 1e-3)).consistent);
  const CheckResult above = with_steady(envelope * (1.0 + 1e-3));
  EXPECT_FALSE(above.consistent);
  ASSERT_FALSE(above.mismatches.empty());
  EXPECT_EQ(above.mismatches.front().rfind("refutation.runs[0].steady_error_max", 0), 0u)
      << above.mismatches.front();
  nlohmann::json stranger = nlohmann::json::parse(text);
  stranger["refutation"]["runs"][0]["scenario"] = "not_a_scenario";
  const CheckResult r = CheckCertificateJson(stranger.dump());
  EXPECT_FALSE(r.consistent);
  bool named = false, uncovered = false;
  for (const std::string& m : r.mismatches) {
    named |= m.rfind("refutation.runs[0].scenario", 0) == 0;
    uncovered |= m.find("no run of scenario") != std::string::npos;  // its own scenario now lacks one
  }
  EXPECT_TRUE(named);
  EXPECT_TRUE(uncovered);
  // A run that claims another start than its scenario's (raising V_T0 and V_T_bound together
  // would loosen both bounds above): inconsistent.
  nlohmann::json start = nlohmann::json::parse(text);
  const double v0 = start["refutation"]["runs"][0]["V_T0"].get<double>();
  start["refutation"]["runs"][0]["V_T0"] = v0 * 10.0;
  start["refutation"]["runs"][0]["V_T_bound"] =
      std::max(v0 * 10.0, start["constants"]["mu_2"]["value"].get<double>());
  bool named_start = false;
  for (const std::string& m : CheckCertificateJson(start.dump()).mismatches) {
    named_start |= m.rfind("refutation.runs[0].V_T0", 0) == 0;
  }
  EXPECT_TRUE(named_start);
}

TEST(Verify, RefutationCatchesAFalseDeclaredBound) {
  // A fast torque disturbance (delta_tau = 0.3 * 40 = 12 rad/s^3) declared as 0.002: the
  // algebra certifies, the simulated V_T leaves the envelope (34), and the verdict is unknown.
  VerifyInput in = ShortHover(0.05, 400);
  in.scenarios[0].tau_d.axes[1].terms.push_back({0.3, 40.0, 0.0});
  in.options.delta_tau = 0.002;
  const Certificate c = Verify(in);
  EXPECT_EQ(c.bounds.delta_tau.evidence, "declared");
  EXPECT_NEAR(c.bounds.delta_tau.formula_value, std::hypot(0.002, 12.0), 1e-12);
  EXPECT_TRUE(c.theorem.all_hold);
  EXPECT_FALSE(c.violations.empty());
  EXPECT_EQ(c.verdict, "unknown");
}

}  // namespace
}  // namespace quadtune::certify
