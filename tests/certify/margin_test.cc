// CertificateMargin: the continuous hard-goal value of a certificate for tuning. Hand-computed
// relative margins, the sign against the verdict for every planted violation, the "unknown"
// verdict and unbounded suprema.
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "certify/certificate.h"
#include "theorem_fixtures.h"

namespace quadtune::certify {
namespace {

using testing_fixtures::SmallConstants;
using testing_fixtures::SmallGains;

/// The margins are quotients of the hand-computed condition values of theorem_test.cc (a few
/// roundings of 1e-16 relative); 1e-12 catches any wrong scale.
constexpr double kMarginTol = 1e-12;

Certificate Make(Mode mode, const control::DobDscGains& g, const TheoremConstants& c,
                 double V_T0) {
  Certificate cert;
  cert.mode = mode;
  cert.gains = g;
  cert.constants = c;
  cert.V_T0 = V_T0;
  cert.theorem = EvaluateTheorem(mode, g, c, V_T0);
  cert.verdict = cert.theorem.all_hold ? "certified" : "not_certified";
  return cert;
}

TEST(CertificateMargin, HandComputedPaperMode) {
  const Certificate cert = Make(Mode::kPaper, SmallGains(), SmallConstants(), 1.0);
  // Relative margins: K1* 1.5/0.5 = 3, K2* 5, K3 4/4 = 1, L1* 9, L2* 11, zeta (100 - ...)/g,
  // Gamma1* 6.2/10 = 0.62, Gamma2* 16.3/20 = 0.815, mu_0 (10 - 5.5/1.5)/10 = 0.6333,
  // V_T0 (10 - 1)/10 = 0.9. The smallest is Gamma1*'s 0.62.
  EXPECT_NEAR(CertificateMargin(cert), 0.62, kMarginTol);
}

TEST(CertificateMargin, BindingConditionChangesWithTheGains) {
  control::DobDscGains g = SmallGains();
  // K3 relative margin 1/4 = 0.25 < 0.62; c0 = 1 then, mu_0 = 5.5, (10 - 5.5)/10 = 0.45.
  g.K3 = {4, 4, 1.0};
  const Certificate cert = Make(Mode::kPaper, g, SmallConstants(), 1.0);
  ASSERT_EQ(cert.verdict, "certified");
  EXPECT_NEAR(CertificateMargin(cert), 0.25, kMarginTol);
}

/// Each condition violated alone: the margin is negative (the tuner's constraint -margin > 0),
/// in both modes.
struct Plant {
  const char* name;
  void (*plant)(control::DobDscGains*, TheoremConstants*, double*);
};

class PlantedMargin : public ::testing::TestWithParam<Plant> {};

TEST_P(PlantedMargin, IsNegative) {
  for (Mode mode : {Mode::kPaper, Mode::kStrict}) {
    control::DobDscGains g = SmallGains();
    TheoremConstants c = SmallConstants();
    double V_T0 = 1.0;
    GetParam().plant(&g, &c, &V_T0);
    const Certificate cert = Make(mode, g, c, V_T0);
    ASSERT_EQ(cert.verdict, "not_certified") << GetParam().name;
    const double m = CertificateMargin(cert);
    EXPECT_LT(m, 0.0) << GetParam().name << " " << ToString(mode);
    EXPECT_TRUE(std::isfinite(m));
  }
}

INSTANTIATE_TEST_SUITE_P(
    CertificateMargin, PlantedMargin,
    ::testing::Values(
        Plant{"K1_star", [](auto* g, auto*, auto*) { g->K1[1] = 0.4; }},
        Plant{"K2_star_at_zero", [](auto* g, auto*, auto*) { g->K2[2] = 0.5; }},  // exactly 0
        Plant{"K3", [](auto* g, auto*, auto*) { g->K3[0] = 0.0; }},
        Plant{"L1_star", [](auto* g, auto*, auto*) { g->L1[0] = 0.3; }},
        Plant{"L2_star", [](auto* g, auto*, auto*) { g->L2[1] = 0.45; }},
        Plant{"zeta", [](auto*, auto* c, auto*) { c->zeta_ref_min = 20.0; }},
        Plant{"Gamma1_star", [](auto* g, auto*, auto*) { g->Gamma1[1] = 0.3; }},
        Plant{"Gamma2_star", [](auto* g, auto*, auto*) { g->Gamma2[2] = 0.5; }},
        Plant{"mu0_below_mu2", [](auto*, auto* c, auto*) { c->mu_2 = 1.5; }},
        Plant{"VT0_within_mu2", [](auto*, auto*, double* v) { *v = 11.0; }},
        Plant{"unbounded_suprema",
              [](auto*, auto* c, auto*) { c->beta_2 = std::numeric_limits<double>::infinity(); }}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

// A failing structural condition makes c0 <= 0, so mu_0 is infinite and mu0_below_mu2 fails
// with margin -inf. The margin is the structural condition's (graded, continuous in the gain),
// not the floor: K1* = 0.4 - 0.5 = -0.1 of scale 0.5 is -0.2, and 0.45 gives -0.1.
TEST(CertificateMargin, IsGradedWhenAFiniteFailureCausesAnInfiniteOne) {
  for (const auto& [k1, expected] : {std::pair{0.4, -0.2}, std::pair{0.45, -0.1}}) {
    control::DobDscGains g = SmallGains();
    g.K1[1] = k1;
    const Certificate cert = Make(Mode::kPaper, g, SmallConstants(), 1.0);
    ASSERT_EQ(cert.verdict, "not_certified");
    ASSERT_FALSE(std::isfinite(cert.theorem.mu_0));
    EXPECT_NEAR(CertificateMargin(cert), expected, kMarginTol) << k1;
  }
}

TEST(CertificateMargin, UnknownVerdictIsNotCertified) {
  // Every condition holds but the refutation found a violation: verdict "unknown".
  Certificate cert = Make(Mode::kStrict, SmallGains(), SmallConstants(), 1.0);
  ASSERT_TRUE(cert.theorem.all_hold);
  cert.verdict = "unknown";
  EXPECT_EQ(CertificateMargin(cert), -kUnknownMarginPenalty);
}

TEST(CertificateMargin, NonFiniteIsClampedToTheFloor) {
  TheoremConstants c = SmallConstants();
  c.psi_max = std::numeric_limits<double>::infinity();  // Gamma1* = -inf
  const Certificate cert = Make(Mode::kStrict, SmallGains(), c, 1.0);
  EXPECT_EQ(CertificateMargin(cert), -kMarginFloor);
}

TEST(CertificateMargin, NoConditionsIsNotCertified) {
  Certificate cert;  // default: verdict "unknown", no conditions evaluated
  EXPECT_EQ(CertificateMargin(cert), -kMarginFloor);
}

}  // namespace
}  // namespace quadtune::certify
