// A certificate as a tuning hard goal: the quadratic certificate's margin is >= 0 exactly when
// certified and graded by the first hypothesis that fails; the search that stops at the first
// proving candidate is a prefix of the full search (same N, fewer candidates); the goal call
// reports refused gains instead of throwing.
#include "certify/goal.h"

#include <gtest/gtest.h>

#include <cmath>

#include "certify/certificate.h"
#include "certify/quadratic.h"
#include "problem/problem.h"

namespace quadtune::certify {
namespace {

problem::Problem Hover() { return problem::LoadProblemFile("problems/hover_450_practical.yaml"); }

/// The hover with a shorter refutation run (the proof does not depend on the duration).
VerifyInput HoverInput(double gamma2) {
  problem::Problem p = Hover();
  p.controller.dob_dsc.Gamma2.setConstant(gamma2);
  VerifyInput in = problem::VerifyInputOf(p);
  in.simulation.duration = 4.0;
  return in;
}

TEST(QuadraticGoal, StoppingAtTheFirstProofIsAPrefixOfTheFullSearch) {
  QuadraticOptions stop;
  stop.search_evaluations = 400;
  stop.stop_when_proved = true;
  const QuadraticCertificate a = VerifyQuadratic(HoverInput(0.01), stop);
  ASSERT_EQ(a.verdict, "certified") << QuadraticSummary(a);
  ASSERT_GT(a.search_evaluations, 0);
  EXPECT_LT(a.search_evaluations, stop.search_evaluations);
  // The full search with exactly that many candidates walks the same path to the same N.
  QuadraticOptions full;
  full.search_evaluations = a.search_evaluations;
  const QuadraticCertificate b = VerifyQuadratic(HoverInput(0.01), full);
  EXPECT_EQ(b.search_evaluations, a.search_evaluations);
  EXPECT_EQ(b.lyap.N, a.lyap.N);
  EXPECT_EQ(b.verdict, "certified");
  EXPECT_EQ(b.level, a.level);
}

TEST(QuadraticGoal, MarginIsNonNegativeExactlyWhenCertifiedAndGraded) {
  QuadraticOptions o;
  o.search_evaluations = 300;
  o.stop_when_proved = true;
  const QuadraticCertificate proved = VerifyQuadratic(HoverInput(0.01), o);
  ASSERT_EQ(proved.verdict, "certified");
  EXPECT_GE(QuadraticMargin(proved), 0.0);
  QuadraticCertificate zero = proved;  // G = 0 (ratio 0): the cap, not +inf
  zero.best_ratio = 0.0;
  EXPECT_EQ(QuadraticMargin(zero), kQuadRatioCap);
  EXPECT_LT(proved.best_ratio, 1.0);
  // 30 ms filters: not proved (reports/quadratic's map), the ratio above 1 but finite.
  const QuadraticCertificate slow = VerifyQuadratic(HoverInput(0.03), o);
  ASSERT_EQ(slow.verdict, "not_certified");
  const double m = QuadraticMargin(slow);
  EXPECT_LT(m, 0.0);
  EXPECT_GE(m, -kQuadRatioCap);
  EXPECT_DOUBLE_EQ(m, -std::log(slow.best_ratio));
  // The tiers, on certificates built by hand: each failing hypothesis lies below the later ones.
  QuadraticCertificate c = proved;
  c.verdict = "not_certified";  // a proof whose run was refuted, say: strictly negative
  EXPECT_LT(QuadraticMargin(c), 0.0);
  EXPECT_GT(QuadraticMargin(c), -1e-6);
  QuadraticCertificate far = c;  // a start above the largest level: graded by how far
  far.starts[0].second = far.options.level_max * 10.0;
  const double above = QuadraticMargin(far);
  EXPECT_DOUBLE_EQ(above, -kQuadRatioCap - 5.0 - std::log(10.0));
  far.starts[0].second = far.options.level_max * 1e9;
  EXPECT_DOUBLE_EQ(QuadraticMargin(far), -kQuadRatioCap - 9.0);  // capped within its tier
  EXPECT_LT(QuadraticMargin(far), above);
  c.best_ratio = std::numeric_limits<double>::infinity();
  const double unbounded = QuadraticMargin(c);
  EXPECT_DOUBLE_EQ(unbounded, -kQuadRatioCap - 10.0);
  c.lyap.lambda = 0.0;
  const double unproved = QuadraticMargin(c);
  EXPECT_LT(unproved, unbounded);
  c.lyap.spectral_abscissa = 2.0;
  const double unstable = QuadraticMargin(c);
  EXPECT_DOUBLE_EQ(unstable, -kQuadRatioCap - 32.0);
  c.lyap.spectral_abscissa = 4.0;
  EXPECT_LT(QuadraticMargin(c), unstable);  // graded inside the tier
  c.box.rates[0].hi = std::numeric_limits<double>::infinity();
  EXPECT_DOUBLE_EQ(QuadraticMargin(c), -kQuadRatioCap - 2000.0);
}

TEST(QuadraticGoal, GoalCallReportsVerdictMarginAndRefusedGains) {
  CertificateGoal goal;
  goal.theorem = Theorem::kQuadratic;
  goal.quadratic.search_evaluations = 300;
  goal.quadratic.stop_when_proved = true;
  const GoalOutcome ok = EvaluateCertificateGoal(HoverInput(0.01), goal);
  EXPECT_EQ(ok.verdict, "certified");
  EXPECT_GE(ok.margin, 0.0);
  EXPECT_TRUE(std::isfinite(ok.bound));
  EXPECT_GT(ok.bound, 0.0);
  EXPECT_TRUE(ok.error.empty());
  const GoalOutcome no = EvaluateCertificateGoal(HoverInput(0.03), goal);
  EXPECT_EQ(no.verdict, "not_certified");
  EXPECT_LT(no.margin, 0.0);
  EXPECT_TRUE(std::isinf(no.bound));
  EXPECT_FALSE(no.explanation.empty());
  // Gains the theorem refuses (a zero filter constant): a result with the reason, not a throw.
  VerifyInput bad = HoverInput(0.01);
  bad.gains.Gamma1.setZero();
  const GoalOutcome refused = EvaluateCertificateGoal(bad, goal);
  EXPECT_EQ(refused.verdict, "not_certified");
  EXPECT_EQ(refused.margin, -kMarginFloor);
  EXPECT_NE(refused.error.find("Gamma1"), std::string::npos) << refused.error;
}

}  // namespace
}  // namespace quadtune::certify
