#include "certify/goal.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "certify/certificate.h"
#include "certify/quadratic.h"

namespace quadtune::certify {

static_assert(GoalOutcome::kGoalMarginFloor == kMarginFloor);

std::string_view ToString(Theorem theorem) {
  return theorem == Theorem::kQuadratic ? "quadratic" : "theorem1";
}

GoalOutcome EvaluateCertificateGoal(VerifyInput in, const CertificateGoal& goal) {
  GoalOutcome out;
  out.theorem = goal.theorem;
  // Both theorems are about the paper's plant (they enforce it too).
  in.airframe.actuation = model::Actuation{};
  try {
    if (goal.theorem == Theorem::kQuadratic) {
      const QuadraticCertificate c = VerifyQuadratic(in, goal.quadratic);
      out.verdict = c.verdict;
      out.margin = QuadraticMargin(c);
      out.explanation = c.verdict == "certified" ? "" : c.explanation;
      if (out.explanation.empty() && c.verdict != "certified") {
        out.explanation = !c.violations.empty() ? c.violations.front()
                          : !c.uncovered.empty() ? c.uncovered.front() : "";
      }
      out.mu_0 = std::numeric_limits<double>::quiet_NaN();
      out.bound = c.verdict == "certified" ? c.e_p_ultimate_bound.maxCoeff() : kInf;
    } else {
      in.options = goal.theorem1;
      const Certificate c = Verify(in);
      out.verdict = c.verdict;
      out.margin = CertificateMargin(c);
      const Condition* first = c.theorem.FirstFailure();
      out.first_failure = first != nullptr ? first->name : "";
      out.explanation = c.verdict == "certified" ? "" : c.explanation;
      out.mu_0 = c.theorem.mu_0;
      out.bound = c.verdict == "certified" ? c.theorem.position_bound : kInf;
    }
  } catch (const std::exception& e) {
    // InputError (gains the theorem refuses) above all; anything else is reported the same
    // way, so that the tuning objective never throws.
    out.verdict = "not_certified";
    out.margin = -kMarginFloor;
    out.error = e.what();
    out.explanation = e.what();
    out.mu_0 = kInf;
    out.bound = kInf;
  }
  // A margin is finite by contract: NaN is the floor, +-inf is clamped to its side.
  if (std::isnan(out.margin)) out.margin = -kMarginFloor;
  out.margin = std::clamp(out.margin, -kMarginFloor, kMarginFloor);
  if (out.verdict != "certified") out.margin = std::min(out.margin, -1e-12);
  return out;
}

}  // namespace quadtune::certify
