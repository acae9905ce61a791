#include "problem/problem.h"

namespace quadtune::problem {

certify::VerifyInput VerifyInputOf(const Problem& problem, int threads) {
  certify::VerifyInput in;
  in.problem_name = problem.name;
  in.airframe = problem.airframe;
  // Theorem 1 is a statement about the paper's plant (1)-(2), which takes (F, tau) exactly: the
  // certificate's runs use it whatever `actuation:` the problem declares (docs/actuation.md).
  in.airframe.actuation = model::Actuation{};
  in.gains = problem.controller.dob_dsc;
  in.simulation = problem.simulation;
  in.metrics = problem.metrics;
  in.scenarios = problem.scenarios;
  in.options = problem.certify;
  in.threads = threads;
  return in;
}

}  // namespace quadtune::problem
