// The tuning objective of a problem, checked and assembled once: the search space, the initial
// point, the objective problem, the certificate goal and the objective function over them.
// `quadtune tune` and `quadtune evaluate` both start here, so the objective an outside
// optimiser sees through `evaluate` is the one the tuner minimises.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "certify/options.h"
#include "cost/objective.h"
#include "problem/problem.h"
#include "tune/search_space.h"
#include "tune/tuner.h"

namespace quadtune::app {

class TuningSetup {
 public:
  /// Checks `p`'s tuning section against its controller: a tuning section, a search space
  /// valid for the controller, initial gains inside the box, the structural conditions of
  /// Theorem 1 guaranteed by the box. `gains_source` names where the controller came from
  /// (for messages; empty: the problem file). @throws InputError.
  static std::unique_ptr<TuningSetup> Make(const problem::Problem& p, const std::string& gains_source);

  TuningSetup(const TuningSetup&) = delete;
  TuningSetup& operator=(const TuningSetup&) = delete;

  const tune::SearchSpace& space() const { return space_; }
  const Eigen::VectorXd& x0() const { return x0_; }
  cost::ObjectiveProblem& objective() { return objective_; }
  /// The certificate goal (tuning.certificate), or null.
  const certify::CertificateGoal* certificate_goal() const { return goal_ ? &*goal_ : nullptr; }
  const tune::ObjectiveFn& fn() const { return fn_; }

 private:
  TuningSetup() = default;
  tune::SearchSpace space_;
  Eigen::VectorXd x0_;
  cost::ObjectiveProblem objective_;
  std::optional<certify::CertificateGoal> goal_;
  tune::ObjectiveFn fn_;
};

/// Total violation of the constraints g <= 0 of an evaluation (sum of the positive parts).
[[nodiscard]] double TotalViolation(const tune::Evaluation& e);

}  // namespace quadtune::app
