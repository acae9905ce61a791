// Members of a problem's uncertainty class as problems: what stress and guarantee evaluate,
// and what they write out for `quadtune simulate` to replay.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "assure/uncertainty.h"
#include "problem/problem.h"
#include "report/metrics_json.h"

namespace quadtune::app {

/// Member `x` of `p`'s class as an ordinary problem: the scenarios of the member, the same
/// airframe (the controller's model), controller and options, no uncertainty section. Its
/// name is p.name + "_" + `suffix`.
[[nodiscard]] problem::Problem MemberProblem(const problem::Problem& p, const Eigen::VectorXd& x,
                                             std::uint64_t noise_stream,
                                             const std::string& suffix);

/// Runs every scenario of member `x` with `p`'s controller and returns its margins against
/// `requirements` (assure::Margins). Scenarios run in parallel when `parallel`. Never throws
/// for numerical trouble (a failed run is a negative margin).
[[nodiscard]] assure::MemberOutcome EvaluateMember(
    const problem::Problem& p, const std::vector<assure::RequirementSpec>& requirements,
    const Eigen::VectorXd& x, std::uint64_t noise_stream, bool parallel);

/// The problem's requirements (assure::Requirements with its tuning goals); InputError if the
/// problem has no uncertainty section.
[[nodiscard]] std::vector<assure::RequirementSpec> RequirementsOf(const problem::Problem& p);

}  // namespace quadtune::app

namespace quadtune::app {

/// One scenario of a problem run with its trace, as `quadtune simulate` writes it.
struct TracedRun {
  std::string scenario;
  std::string trace_file;  ///< "trace.csv" for the first, "trace_<name>.csv" for the others.
  std::string trace_csv;
  report::ScenarioMetrics metrics;
};
/// Every scenario of `p` with its controller, traced at output.trace_period.
[[nodiscard]] std::vector<TracedRun> RunWithTraces(const problem::Problem& p);

}  // namespace quadtune::app
