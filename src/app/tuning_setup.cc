#include "app/tuning_setup.h"

#include <algorithm>

#include "common/errors.h"
#include "tune/problem_objective.h"

namespace quadtune::app {

std::unique_ptr<TuningSetup> TuningSetup::Make(const problem::Problem& p, const std::string& gains_source) {
  if (!p.tuning.present) {
    throw InputError(p.source_file + ": tuning: missing section; this command needs "
                     "tuning: {gains, goals} (see problems/quad_450.yaml)");
  }
  std::unique_ptr<TuningSetup> s(new TuningSetup());
  s->space_ = tune::SearchSpace(p.tuning.parameters);
  // --gains may bring another controller than the one the tuning section names gains of.
  ThrowIfAny([&] {
    auto errors = s->space_.Validate(p.controller, "tuning.gains.");
    for (auto& e : errors) {
      e.file = p.source_file;
      e.message += " (the controller is '" + p.controller.type + "'" +
                   (gains_source.empty() ? "" : ", from --gains " + gains_source) + ")";
    }
    return errors;
  }());
  s->x0_ = s->space_.Extract(p.controller);
  for (int i = 0; i < s->space_.size(); ++i) {
    const auto& q = s->space_.parameters()[static_cast<std::size_t>(i)];
    if (s->x0_[i] < q.min || s->x0_[i] > q.max) {
      throw InputError(p.source_file + ": tuning.gains." + q.block + ": the initial value " +
                       FormatNumber(s->x0_[i]) + " of " + q.name + " lies outside [" +
                       FormatNumber(q.min) + ", " + FormatNumber(q.max) + "]");
    }
  }
  ThrowIfAny([&] {
    auto errors = tune::StructuralBoxErrors(p.controller, s->space_, "tuning.gains.");
    for (auto& e : errors) e.file = p.source_file;
    return errors;
  }());
  s->objective_ = cost::ObjectiveProblem{p.airframe, p.scenarios, p.simulation, p.metrics, p.tuning.objective};
  // The certificate as a hard goal (tuning.certificate): Theorem 1 with the problem's certify:
  // options in the requested mode, or the quadratic certificate.
  if (p.tuning.certificate) {
    certify::CertificateGoal goal;
    goal.theorem = p.tuning.certificate->theorem;
    goal.theorem1 = p.certify;
    goal.theorem1.mode = p.tuning.certificate->mode;
    // The quadratic goal asks only "proved or not": the search stops at the first proving
    // candidate, within the goal's budget (the tuned gains' certificate afterwards uses the
    // full search of `quadtune verify --theorem quadratic`).
    goal.quadratic.search_evaluations = p.tuning.certificate->search;
    goal.quadratic.stop_when_proved = true;
    s->goal_ = goal;
  }
  s->fn_ = tune::MakeProblemObjective(s->objective_, p.controller, s->space_, s->certificate_goal());
  return s;
}

double TotalViolation(const tune::Evaluation& e) {
  double v = 0.0;
  for (double c : e.constraints) v += std::max(0.0, c);
  return v;
}

}  // namespace quadtune::app
