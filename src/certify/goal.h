// A certificate as a tuning hard goal (`tuning.certificate: strict|paper|quadratic`): one call
// that verifies a gain set with the goal's theorem and says, in plain values, whether it is
// certified and how far it is from it. The tuning objective (tune/problem_objective.cc) calls it
// at every evaluation; it never throws for gains the theorem refuses, it reports them.
#pragma once

#include <string>

#include "certify/options.h"
#include "certify/verify.h"

namespace quadtune::certify {

struct GoalOutcome {
  Theorem theorem = Theorem::kTheorem1;
  std::string verdict = "not_certified";  ///< "certified", "not_certified" or "unknown".
  /// Finite, >= 0 exactly when certified (CertificateMargin or QuadraticMargin): the
  /// constraint -margin <= 0.
  double margin = -kGoalMarginFloor;
  /// Theorem 1: the first failing condition; quadratic: empty ("explanation" says why).
  std::string first_failure;
  std::string explanation;  ///< Why not certified (empty when certified).
  /// Theorem 1: mu_0; quadratic: NaN (it has no such constant).
  double mu_0 = 0.0;
  /// Theorem 1: the position bound [m]; quadratic: the largest ultimate |e_p,i| bound [m];
  /// +inf when not certified.
  double bound = 0.0;
  std::string error;  ///< The gains were refused (InputError): its message.

  /// The floor of the margin (the same as Theorem 1's kMarginFloor).
  static constexpr double kGoalMarginFloor = 1e6;
};

/// Verifies `in.gains` with the goal's theorem (the options of `in` are replaced by the
/// goal's). Gains the theorem refuses give verdict not_certified with `error` set.
[[nodiscard]] GoalOutcome EvaluateCertificateGoal(VerifyInput in, const CertificateGoal& goal);

[[nodiscard]] std::string_view ToString(Theorem theorem);

}  // namespace quadtune::certify
