// The tuning objective of a problem: gains from the search vector, every scenario simulated
// (in parallel when allowed), goals aggregated. The structural conditions of Theorem 1
// (K1, K2, L1, L2 > 1/2, K3 > 0 for DOB-DSC) are lower bounds on single gains, so they are
// imposed on the search box itself (StructuralBoxErrors) and hold at every evaluated point.
#pragma once

#include "certify/options.h"
#include "control/controller_spec.h"
#include "cost/objective.h"
#include "tune/search_space.h"
#include "tune/tuner.h"

namespace quadtune::tune {

/// Constraints g <= 0 of the structural conditions of Theorem 1 on `spec`'s gains:
/// 1/2 - K1_i, 1/2 - K2_i, -K3_i, 1/2 - L1_i, 1/2 - L2_i (DOB-DSC); none for other laws.
[[nodiscard]] std::vector<double> StructuralConstraints(const control::ControllerSpec& spec);
[[nodiscard]] std::vector<std::string> StructuralConstraintNames(const control::ControllerSpec& spec);

/// The structural conditions the box [min, max] of `space` (with the fixed gains of `spec`)
/// does not guarantee, each naming the gain and the bound it needs.
[[nodiscard]] std::vector<ValidationError> StructuralBoxErrors(const control::ControllerSpec& spec,
                                                               const SearchSpace& space,
                                                               const std::string& prefix);

/// Evaluates `problem` at gains `spec` (scenarios in parallel when `parallel`), in the form
/// the tuner needs. Thread-safe; never throws.
///
/// With `certificate` (DOB-DSC only), a certificate is a hard goal: the gains are verified as
/// `quadtune verify` does (certify/goal.h: Theorem 1 with the goal's options, or the quadratic
/// certificate with its search), the constraint -margin <= 0 is appended after the goals'
/// constraints (CertificateMargin or QuadraticMargin: finite, graded, >= 0 exactly when
/// certified), and feasibility needs the verdict "certified". A Theorem 1 goal adds mu_0 to
/// the Pareto objectives. The summary goes to Evaluation::detail ("certificate": theorem,
/// verdict, margin, position_bound, and for Theorem 1 mu_0 and the first failing condition).
[[nodiscard]] Evaluation EvaluateGains(const cost::ObjectiveProblem& problem,
                                       const control::ControllerSpec& spec, bool parallel,
                                       cost::ObjectiveResult* full = nullptr,
                                       const certify::CertificateGoal* certificate = nullptr);

/// x -> gains -> EvaluateGains. `certificate` (optional) must outlive the function.
[[nodiscard]] ObjectiveFn MakeProblemObjective(const cost::ObjectiveProblem& problem,
                                               const control::ControllerSpec& base,
                                               const SearchSpace& space,
                                               const certify::CertificateGoal* certificate = nullptr);

}  // namespace quadtune::tune
