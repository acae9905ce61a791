// Mutation tests of the certifier (issue 7): errors planted in a certified problem must end
// "not_certified" or "unknown" (or be rejected as bad input), never "certified".
//
// The base is problems/hover_450_certified.yaml (certified in strict mode, README
// "Certificates") shortened to 0.01 s with small certify sample counts, so one Verify takes
// well under a second (as tests/data/tune/hover_certificate_goal.yaml with Gamma2 = 1e-7 s).
// Every input goes through problem::LoadProblemString, as `quadtune verify` does.
//
// What is planted:
//   - for each condition of Theorem 1, a gain change that violates it and none of the
//     conditions checked before it (conditions after it may fail as consequences: c0 <= 0
//     makes mu_0 infinite; unbounded suprema break the Gamma rows);
//   - sign flips of every gain (bad input: the loader and Verify reject them);
//   - declared bounds (certify.declared.delta_d / delta_tau / mu_1) below the true suprema,
//     and a true but tighter one (accepted);
//   - tampered constants of a certificate.json (CheckCertificateJson reports a mismatch).
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "certify/certificate.h"
#include "certify/theorem.h"
#include "certify/verify.h"
#include "common/errors.h"
#include "problem/problem.h"

namespace quadtune::certify {
namespace {

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << path;
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Replaces the one occurrence of `from` (the test fails if there is not exactly one).
void ReplaceOnce(std::string* text, const std::string& from, const std::string& to) {
  const std::size_t at = text->find(from);
  ASSERT_NE(at, std::string::npos) << "not in the problem text: " << from;
  ASSERT_EQ(text->find(from, at + 1), std::string::npos) << "twice in the problem text: " << from;
  text->replace(at, from.size(), to);
}

/// problems/hover_450_certified.yaml, shortened (0.01 s = 1e5 RK4 steps of 1e-7 s) and with
/// the certify sample counts of tests/data/tune/hover_certificate_goal.yaml.
std::string ShortHoverText() {
  std::string t = ReadText("problems/hover_450_certified.yaml");
  ReplaceOnce(&t, "duration: 0.2 ", "duration: 0.01 ");
  ReplaceOnce(&t, "steady_state_from: 0.1 ", "steady_state_from: 0.005 ");
  ReplaceOnce(&t, "trace_period: 0.01", "trace_period: 0.001");
  ReplaceOnce(&t, "mu2_grid: 16", "mu2_grid: 8");
  ReplaceOnce(&t, "mu2_refine: 6", "mu2_refine: 3");
  ReplaceOnce(&t, "samples: 2000", "samples: 50");
  ReplaceOnce(&t, "local_starts: 3", "local_starts: 1");
  ReplaceOnce(&t, "local_evaluations: 400", "local_evaluations: 200");
  return t;
}

VerifyInput InputFrom(const std::string& text) {
  const problem::Problem p = problem::LoadProblemString(text, "hover_450_certified (short)");
  return problem::VerifyInputOf(p);
}

VerifyInput Base() { return InputFrom(ShortHoverText()); }

const Condition& Find(const Certificate& c, const std::string& name) {
  for (const Condition& k : c.theorem.conditions) {
    if (k.name == name) return k;
  }
  ADD_FAILURE() << "no condition " << name;
  return c.theorem.conditions.front();
}

/// The planted error must not certify; `violated` must be the first condition that fails (so
/// every condition checked before it holds) and must fail.
void ExpectRefusedFor(const Certificate& c, const std::string& violated) {
  EXPECT_NE(c.verdict, "certified") << violated << ": " << c.explanation;
  EXPECT_TRUE(c.verdict == "not_certified" || c.verdict == "unknown") << c.verdict;
  ASSERT_NE(c.theorem.FirstFailure(), nullptr) << c.explanation;
  EXPECT_EQ(c.theorem.FirstFailure()->name, violated) << c.explanation;
  EXPECT_FALSE(Find(c, violated).holds);
  // What the certificate says is what check-certificate recomputes.
  const CheckResult check = CheckCertificateJson(CertificateJson(c));
  EXPECT_TRUE(check.consistent) << (check.mismatches.empty() ? "" : check.mismatches.front());
  EXPECT_EQ(check.verdict, c.verdict);
}

TEST(CertifierMutation, TheUnmutatedShortProblemIsCertified) {
  const Certificate c = Verify(Base());
  EXPECT_EQ(c.verdict, "certified") << c.explanation;
  EXPECT_TRUE(c.theorem.all_hold);
  EXPECT_TRUE(c.violations.empty());
  EXPECT_EQ(c.bounds.delta_d.evidence, "formula");
  EXPECT_EQ(c.bounds.delta_tau.evidence, "formula");
}

// --- One condition of Theorem 1 at a time -------------------------------------------------

TEST(CertifierMutation, K1AtOneHalfViolatesK1Star) {
  VerifyInput in = Base();
  in.gains.K1[1] = 0.5;  // K1* = K1 - I/2 > 0 is strict: one entry at exactly 1/2 fails it
  const Certificate c = Verify(in);
  ExpectRefusedFor(c, "K1_star");
  EXPECT_EQ(Find(c, "K1_star").lambda_min, 0.0);
}

TEST(CertifierMutation, K2BelowOneHalfViolatesK2Star) {
  VerifyInput in = Base();
  in.gains.K2[2] = 0.4;
  ExpectRefusedFor(Verify(in), "K2_star");
}

TEST(CertifierMutation, K3AtZeroIsBadInputBeforeTheTheorem) {
  // K3 > 0 is the condition, and the input validation already demands every gain > 0: a K3
  // that violates the condition never reaches it (InputError); the algebra alone refuses it.
  VerifyInput in = Base();
  in.gains.K3[0] = 0.0;
  EXPECT_THROW((void)Verify(in), InputError);
  const Certificate base = Verify(Base());
  const TheoremResult t = EvaluateTheorem(Mode::kStrict, in.gains, base.constants, base.V_T0);
  ASSERT_NE(t.FirstFailure(), nullptr);
  EXPECT_EQ(t.FirstFailure()->name, "K3");
  EXPECT_FALSE(t.all_hold);
}

TEST(CertifierMutation, L1BelowOneHalfViolatesL1Star) {
  VerifyInput in = Base();
  in.gains.L1[0] = 0.45;
  ExpectRefusedFor(Verify(in), "L1_star");
}

TEST(CertifierMutation, L2AtOneHalfViolatesL2Star) {
  VerifyInput in = Base();
  in.gains.L2[1] = 0.5;
  ExpectRefusedFor(Verify(in), "L2_star");
}

TEST(CertifierMutation, StiffVerticalGainViolatesZetaPositiveOnTheSet) {
  // zeta_min = zeta_ref_min - r sqrt(1 + (k13 + gp3)^2) - gp3^2 R_z with R_z >= r/gp3: a
  // vertical Gamma_p of 1000 1/s puts the tilt ceiling (zeta_min = 0) below any mu_2 the
  // theorem can use. The initial error is horizontal, so V_T(0) does not change.
  VerifyInput in = Base();
  in.gains.Gamma_p[2] = 1000.0;
  const Certificate c = Verify(in);
  ExpectRefusedFor(c, "zeta_positive_on_set");
  EXPECT_LE(c.theorem.zeta_min, 0.0);
}

TEST(CertifierMutation, SlowGamma1FilterViolatesGamma1Star) {
  // Gamma1* = Gamma1^-1 - (beta_1^2/(2 eps) + Psi_max/2) I needs 1/Gamma1 > Psi_max/2 ~ g^2/2
  // = 48 for every eps: one filter constant of 0.03 s (1/Gamma1 = 33) breaks it.
  VerifyInput in = Base();
  in.gains.Gamma1[1] = 0.03;
  ExpectRefusedFor(Verify(in), "Gamma1_star");
}

TEST(CertifierMutation, SlowGamma2FilterViolatesGamma2Star) {
  // Gamma2* needs 1/Gamma2 > y_max^2/2 >= 1/2 for every eps: Gamma2 = 3 s breaks it.
  VerifyInput in = Base();
  in.gains.Gamma2[2] = 3.0;
  ExpectRefusedFor(Verify(in), "Gamma2_star");
}

TEST(CertifierMutation, Gamma2OfTenMicrosecondsViolatesMu0BelowMu2Only) {
  // Gamma2 = 1e-5 s (tests/data/tune/hover_certificate_goal.yaml's start): Gamma2* can still
  // be met with a large Young constant eps, but eps enters c1, so mu_0 >= mu_2 at every mu_2
  // the search tries. Every matrix condition holds; only mu_0 < mu_2 fails.
  VerifyInput in = Base();
  in.gains.Gamma2 = Eigen::Vector3d::Constant(1e-5);
  const Certificate c = Verify(in);
  ExpectRefusedFor(c, "mu0_below_mu2");
  for (const Condition& k : c.theorem.conditions) {
    if (k.name != "mu0_below_mu2") {
      EXPECT_TRUE(k.holds) << k.name;
    }
  }
  EXPECT_GE(c.theorem.mu_0, c.constants.mu_2);
}

TEST(CertifierMutation, LargeInitialVTIsNeverAcceptedAboveMu2) {
  // V_T(0) <= mu_2 cannot be the failing condition of Verify: the mu_2 search only tries
  // mu_2 >= V_T(0). A gain that raises V_T(0) (a horizontal Gamma_p of 100 1/s: e_1 = 1 m/s at
  // the 1 cm offset) forces a large mu_2, where the other conditions fail instead.
  VerifyInput in = Base();
  in.gains.Gamma_p[0] = 100.0;
  const Certificate c = Verify(in);
  EXPECT_NE(c.verdict, "certified") << c.explanation;
  EXPECT_GT(c.V_T0, 100.0 * Verify(Base()).V_T0);
  EXPECT_TRUE(Find(c, "VT0_within_mu2").holds);
  EXPECT_LE(c.V_T0, c.constants.mu_2);
  // The condition itself: the base certificate's constants with V_T(0) just above mu_2.
  const Certificate base = Verify(Base());
  const TheoremResult t =
      EvaluateTheorem(Mode::kStrict, base.gains, base.constants, base.constants.mu_2 * 1.01);
  ASSERT_NE(t.FirstFailure(), nullptr);
  EXPECT_EQ(t.FirstFailure()->name, "VT0_within_mu2");
  EXPECT_FALSE(t.all_hold);
}

// --- Sign flips --------------------------------------------------------------------------

TEST(CertifierMutation, SignFlipOfAnyGainIsBadInputInTheLoaderAndInVerify) {
  // Every gain of the DOB-DSC law is a positive diagonal matrix (eps2 a positive number):
  // a sign flip is rejected as bad input, by the problem loader (naming the key) and by Verify
  // itself for callers that build VerifyInput by hand; it never reaches the theorem, so it
  // can never certify.
  const std::string text = ShortHoverText();
  const char* const rows[][2] = {
      {"K1: [2, 2, 2]", "K1: [2, -2, 2]"},       {"K2: [2, 2, 2]", "K2: [-2, 2, 2]"},
      {"K3: [2, 2, 2]", "K3: [2, 2, -2]"},       {"L1: [3, 3, 3]", "L1: [3, -3, 3]"},
      {"L2: [3, 3, 3]", "L2: [-3, 3, 3]"},       {"Gamma_p: [1, 1, 1]", "Gamma_p: [1, 1, -1]"},
      {"Gamma1: [0.015, 0.015]", "Gamma1: [-0.015, 0.015]"},
      {"Gamma2: [1.0e-7, 1.0e-7, 1.0e-7]", "Gamma2: [1.0e-7, -1.0e-7, 1.0e-7]"},
      {"eps2: 0.01", "eps2: -0.01"}};
  for (const auto& row : rows) {
    std::string t = text;
    ReplaceOnce(&t, row[0], row[1]);
    try {
      (void)problem::LoadProblemString(t);
      ADD_FAILURE() << "loaded: " << row[1];
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("controller.gains."), std::string::npos) << e.what();
    }
  }
  const VerifyInput base = Base();
  auto flipped = [&](auto&& mutate) {
    VerifyInput in = base;
    mutate(in.gains);
    EXPECT_THROW((void)Verify(in), InputError);
  };
  flipped([](control::DobDscGains& g) { g.K1 = -g.K1; });
  flipped([](control::DobDscGains& g) { g.K2[0] = -g.K2[0]; });
  flipped([](control::DobDscGains& g) { g.K3[2] = -g.K3[2]; });
  flipped([](control::DobDscGains& g) { g.L1[1] = -g.L1[1]; });
  flipped([](control::DobDscGains& g) { g.L2 = -g.L2; });
  flipped([](control::DobDscGains& g) { g.Gamma_p[2] = -g.Gamma_p[2]; });
  flipped([](control::DobDscGains& g) { g.Gamma1[0] = -g.Gamma1[0]; });
  flipped([](control::DobDscGains& g) { g.Gamma2 = -g.Gamma2; });
  flipped([](control::DobDscGains& g) { g.eps2 = -g.eps2; });
  // A negative declared bound is bad input too.
  std::string t = text;
  ReplaceOnce(&t, "  seed: 1\n", "  seed: 1\n  declared: {delta_d: -0.001}\n");
  try {
    (void)problem::LoadProblemString(t);
    ADD_FAILURE() << "loaded a negative declared bound";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("certify.declared.delta_d"), std::string::npos)
        << e.what();
  }
}

// --- Declared disturbance bounds below the true suprema -----------------------------------

/// The base problem with a certify option added (e.g. "declared: {delta_d: 0}").
VerifyInput WithCertifyOption(const std::string& line, const std::string& extra_scenario_text = "") {
  std::string t = ShortHoverText();
  ReplaceOnce(&t, "  seed: 1\n", "  seed: 1\n  " + line + "\n");
  if (!extra_scenario_text.empty()) {
    ReplaceOnce(&t, "        - {axis: y, amplitude: 0.02, omega: 0.1, phase: 1.0}\n",
                "        - {axis: y, amplitude: 0.02, omega: 0.1, phase: 1.0}\n" +
                    extra_scenario_text);
  }
  return InputFrom(t);
}

/// Whether some refutation violation names the declared bound `name`.
bool NamesDeclared(const Certificate& c, const std::string& name) {
  for (const std::string& v : c.violations) {
    if (v.find("declared " + name + " = ") != std::string::npos) return true;
  }
  return false;
}

TEST(CertifierMutation, LargeHiddenForceRateDeclaredSmallIsRefuted) {
  // A 2 m/s^2 force disturbance at 60 rad/s (delta_d ~ 120 m/s^3) declared as 0.003: the
  // algebra certifies with the declared bound, but the scenario's own d'(t) reaches ~120 at a
  // sampled time, so the premise is refuted and the verdict is unknown, never certified.
  const VerifyInput in = WithCertifyOption(
      "declared: {delta_d: 0.003}", "        - {axis: x, amplitude: 2.0, omega: 60}\n");
  const Certificate c = Verify(in);
  EXPECT_EQ(c.bounds.delta_d.evidence, "declared");
  EXPECT_GT(c.bounds.delta_d.formula_value, 100.0);
  EXPECT_GT(c.bounds.delta_d.sampled_value, 100.0);
  EXPECT_NE(c.verdict, "certified") << c.explanation;
  EXPECT_TRUE(c.verdict == "not_certified" || c.verdict == "unknown") << c.verdict;
  EXPECT_TRUE(NamesDeclared(c, "delta_d")) << c.explanation;
  const CheckResult check = CheckCertificateJson(CertificateJson(c));
  EXPECT_TRUE(check.consistent) << (check.mismatches.empty() ? "" : check.mismatches.front());
  EXPECT_EQ(check.verdict, c.verdict);
}

TEST(CertifierMutation, SmallUnderDeclaredBoundsAreRefutedByTheSampledLowerBound) {
  // Declaring delta_d = delta_tau = 0 for the base problem (true suprema 0.00248 m/s^3 and
  // 0.002 rad/s^3) changes c1 by ~1e-5: far too little for V_T(t) to leave its envelope, so
  // only the check against the scenarios' own sampled d'(t) can see it. Before that check
  // (session 2's finding) this certified on a false premise.
  const VerifyInput in = WithCertifyOption("declared: {delta_d: 0, delta_tau: 0}");
  const Certificate c = Verify(in);
  EXPECT_EQ(c.bounds.delta_d.value, 0.0);
  EXPECT_GT(c.bounds.delta_d.sampled_value, 0.0);
  EXPECT_GT(c.bounds.delta_tau.sampled_value, 0.0);
  EXPECT_TRUE(c.theorem.all_hold) << c.explanation;  // the algebra alone is fooled
  EXPECT_EQ(c.verdict, "unknown") << c.explanation;
  EXPECT_TRUE(NamesDeclared(c, "delta_d"));
  EXPECT_TRUE(NamesDeclared(c, "delta_tau"));
}

TEST(CertifierMutation, ADeclaredBoundJustBelowTheTrueSupremumIsRefuted) {
  // Base force disturbance d' = 0.002 [cos(0.1 t), cos(0.1 t + 1), 0]: sup ||d'|| is
  // 0.002 sqrt(1 + cos 1) = 0.0024823 in closed form (cos^2 a + cos^2(a + 1) = 1 + cos(2a + 1)
  // cos 1), below the formula bound 0.002 sqrt 2 = 0.0028284. The grid (1001 samples over one
  // 62.8 s period, bounds.h) comes within ~2e-5 relative of the peak, so 0.2% below it is seen.
  const double sup = 0.002 * std::sqrt(1.0 + std::cos(1.0));
  const VerifyInput in = WithCertifyOption("declared: {delta_d: 0.002478}");
  const Certificate c = Verify(in);
  EXPECT_LE(c.bounds.delta_d.sampled_value, sup * (1.0 + 1e-12));  // a lower bound, always
  EXPECT_GE(c.bounds.delta_d.sampled_value, sup * (1.0 - 1e-4));
  EXPECT_NEAR(c.bounds.delta_d.formula_value, 0.002 * std::sqrt(2.0), 1e-15);
  EXPECT_NE(c.verdict, "certified") << c.explanation;
  EXPECT_TRUE(NamesDeclared(c, "delta_d"));
}

TEST(CertifierMutation, ATightButTrueDeclaredBoundIsAcceptedAndSaysDeclared) {
  // 0.00249 lies between the true supremum (0.0024823) and the formula's triangle bound
  // (0.0028284): a true, tighter premise. It certifies, and certificate.json says the value is
  // declared, with the formula and the sampled values beside it.
  const VerifyInput in = WithCertifyOption("declared: {delta_d: 0.00249}");
  const Certificate c = Verify(in);
  EXPECT_EQ(c.verdict, "certified") << c.explanation;
  EXPECT_FALSE(NamesDeclared(c, "delta_d"));
  const nlohmann::json j = nlohmann::json::parse(CertificateJson(c));
  const nlohmann::json& k = j["constants"]["delta_d"];
  EXPECT_EQ(k["evidence"], "declared");
  EXPECT_EQ(k["value"].get<double>(), 0.00249);
  EXPECT_GT(k["formula_value"].get<double>(), 0.00249);
  EXPECT_LT(k["sampled_value"].get<double>(), 0.00249);
}

TEST(CertifierMutation, ADeclaredBoundWithAJumpStepIsRefuted) {
  // A jump has no finite derivative: no declared delta_tau can be true for it.
  std::string t = ShortHoverText();
  ReplaceOnce(&t, "  seed: 1\n", "  seed: 1\n  declared: {delta_tau: 10}\n");
  ReplaceOnce(&t, "        - {axis: x, amplitude_rad_s2: 0.01, omega: 0.2}\n",
              "        - {axis: x, amplitude_rad_s2: 0.01, omega: 0.2}\n"
              "      steps:\n        - {time: 0.004, rise_time: 0, value: [0, 0, 0.001]}\n");
  const Certificate c = Verify(InputFrom(t));
  EXPECT_TRUE(std::isinf(c.bounds.delta_tau.sampled_value));
  EXPECT_NE(c.verdict, "certified") << c.explanation;
  EXPECT_TRUE(NamesDeclared(c, "delta_tau")) << c.explanation;
}

TEST(CertifierMutation, AnUnderDeclaredMu1IsRefuted) {
  // mu_1 (Assumption 2) of a setpoint at height 1: ||p_r|| = 1, so mu_1 >= 1.
  const VerifyInput in = WithCertifyOption("declared: {mu_1: 0.5}");
  const Certificate c = Verify(in);
  EXPECT_NEAR(c.bounds.mu_1.sampled_value, 1.0, 1e-15);
  EXPECT_NE(c.verdict, "certified") << c.explanation;
  EXPECT_TRUE(NamesDeclared(c, "mu_1")) << c.explanation;
}

// --- Tampered certificate.json -----------------------------------------------------------

TEST(CertifierMutation, EveryTamperedConstantIsAMismatch) {
  const std::string text = CertificateJson(Verify(Base()));
  ASSERT_TRUE(CheckCertificateJson(text).consistent);
  const nlohmann::json fresh = nlohmann::json::parse(text);
  auto expect_mismatch = [&](const std::string& what, auto&& tamper) {
    nlohmann::json j = fresh;
    tamper(j);
    const CheckResult r = CheckCertificateJson(j.dump());
    EXPECT_FALSE(r.consistent) << what;
    EXPECT_FALSE(r.mismatches.empty()) << what;
  };
  for (const char* name :
       {"delta_d", "delta_tau", "beta_1", "beta_2", "psi_max", "y_max", "eps", "mu_2"}) {
    expect_mismatch(std::string("constants.") + name, [&](nlohmann::json& j) {
      nlohmann::json& v = j["constants"][name]["value"];
      v = v.get<double>() * 1.5 + 1e-3;
    });
  }
  expect_mismatch("constants.zeta_ref_min (zeta_min <= 0)",
                  [](nlohmann::json& j) { j["constants"]["zeta_ref_min"]["value"] = -1.0; });
  expect_mismatch("V_T0 above mu_2", [](nlohmann::json& j) {
    j["V_T0"] = j["constants"]["mu_2"]["value"].get<double>() * 2.0;
  });
  for (const char* key : {"c0", "c1", "mu_0", "position_bound"}) {
    expect_mismatch(key, [&](nlohmann::json& j) { j[key] = j[key].get<double>() * 0.5; });
  }
  expect_mismatch("gains.K1", [](nlohmann::json& j) { j["gains"]["K1"][0] = 0.5; });
  expect_mismatch("gains.Gamma2", [](nlohmann::json& j) { j["gains"]["Gamma2"][1] = 1e-3; });
  expect_mismatch("conditions[7].holds", [](nlohmann::json& j) {
    j["conditions"][7]["holds"] = false;
  });
  expect_mismatch("verdict", [](nlohmann::json& j) { j["verdict"] = "not_certified"; });
  expect_mismatch("mode", [](nlohmann::json& j) { j["mode"] = "paper"; });
  // A violation added to the refutation turns the recomputed verdict to "unknown".
  expect_mismatch("refutation.violations", [](nlohmann::json& j) {
    j["refutation"]["violations"].push_back("planted");
  });
}

TEST(CertifierMutation, ACoordinatedForgeryPassesTheAlgebraCheck) {
  // What check-certificate is not: it re-does the algebra from the recorded constants; it does
  // not re-derive the constants (that needs the problem and the simulation: quadtune verify).
  // A certificate whose constants and every derived number are changed together passes.
  const Certificate c = Verify(Base());
  nlohmann::json j = nlohmann::json::parse(CertificateJson(c));
  TheoremConstants forged = c.constants;
  forged.delta_d = 0.0;
  const TheoremResult t = EvaluateTheorem(c.mode, c.gains, forged, c.V_T0);
  j["constants"]["delta_d"]["value"] = 0.0;
  for (std::size_t i = 0; i < t.conditions.size(); ++i) {
    j["conditions"][i]["margin"] = t.conditions[i].margin;
  }
  j["c1"] = t.c1;
  j["mu_0"] = t.mu_0;
  j["position_bound"] = t.position_bound;
  const CheckResult r = CheckCertificateJson(j.dump());
  EXPECT_TRUE(r.consistent) << (r.mismatches.empty() ? "" : r.mismatches.front());
  EXPECT_EQ(r.verdict, "certified");
}

}  // namespace
}  // namespace quadtune::certify
