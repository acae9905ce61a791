#include "app/member.h"

#include "tune/problem_objective.h"

namespace quadtune::app {

problem::Problem MemberProblem(const problem::Problem& p, const Eigen::VectorXd& x,
                               std::uint64_t noise_stream, const std::string& suffix) {
  problem::Problem m = p;
  m.scenarios = assure::MemberScenarios(p.scenarios, p.uncertainty, x, noise_stream);
  m.uncertainty = assure::UncertaintyClass{};
  m.tuning.robust.reset();  // it needs the class, which a member no longer has
  m.name = p.name + "_" + suffix;
  return m;
}

assure::MemberOutcome EvaluateMember(const problem::Problem& p,
                                     const std::vector<assure::RequirementSpec>& requirements,
                                     const Eigen::VectorXd& x, std::uint64_t noise_stream,
                                     bool parallel) {
  const cost::ObjectiveProblem objective{
      p.airframe, assure::MemberScenarios(p.scenarios, p.uncertainty, x, noise_stream),
      p.simulation, p.metrics, p.tuning.objective};
  cost::ObjectiveResult full;
  (void)tune::EvaluateGains(objective, p.controller, parallel, &full);
  return assure::Margins(requirements, std::move(full.scenarios), p.simulation.duration);
}

std::vector<assure::RequirementSpec> RequirementsOf(const problem::Problem& p) {
  if (!p.uncertainty.present) {
    throw InputError(p.source_file + ": uncertainty: missing section; stress and guarantee "
                     "need a declared class (see docs/assurance.md and problems/quad_450_envelope.yaml)");
  }
  return assure::Requirements(p.uncertainty, p.tuning.objective);
}

}  // namespace quadtune::app

#include <cmath>
#include <sstream>

#include "cost/run.h"
#include "sim/trace.h"

namespace quadtune::app {

std::vector<TracedRun> RunWithTraces(const problem::Problem& p) {
  const auto controller = control::MakeController(p.controller, p.airframe);
  const std::int64_t decimation =
      std::max<std::int64_t>(1, std::llround(p.output.trace_period / p.simulation.sample_period));
  std::vector<TracedRun> out;
  for (std::size_t i = 0; i < p.scenarios.size(); ++i) {
    const scenario::Scenario& s = p.scenarios[i];
    const cost::RunOutput run =
        cost::RunScenario(p.airframe, *controller, s, p.simulation, p.metrics, decimation);
    std::ostringstream csv;
    sim::WriteTraceCsv(run.trace, scenario::PlantAirframe(p.airframe, s), csv);
    out.push_back({s.name, i == 0 ? "trace.csv" : "trace_" + s.name + ".csv", csv.str(),
                   {s.name, run.metrics, run.sim.rhs_evaluations, run.sim.steps}});
  }
  return out;
}

}  // namespace quadtune::app
