#include "app/stress.h"

#include <chrono>
#include <cmath>
#include <sstream>

#include "app/json_util.h"

#include "app/run_support.h"
#include "cluster/cluster.h"
#include "tune/search_space.h"

namespace quadtune::app {

namespace {

using nlohmann::ordered_json;

using internal::Num;

}  // namespace

tune::TunerOptions StressOptionsOf(const StressInput& in) {
  const auto& s = in.problem.uncertainty.stress;
  tune::TunerOptions o;
  o.stages = s.stages;
  o.starts = s.starts;
  o.seed = in.seed.value_or(s.seed);
  o.threads = in.threads;
  if (in.budget) ScaleStagesToBudget(*in.budget, "--budget", &o);
  return o;
}

namespace {

ordered_json MemberJson(const std::vector<assure::UncertainParameter>& params,
                        const Eigen::VectorXd& x) {
  ordered_json j = ordered_json::object();
  for (std::size_t i = 0; i < params.size(); ++i) j[params[i].name] = x[static_cast<Eigen::Index>(i)];
  return j;
}

ordered_json OutcomeJson(const std::vector<assure::RequirementSpec>& reqs,
                         const assure::MemberOutcome& m) {
  ordered_json margins = ordered_json::array();
  for (std::size_t i = 0; i < reqs.size() && i < m.margins.size(); ++i) {
    margins.push_back({{"requirement", reqs[i].name}, {"margin", Num(m.margins[i])},
                       {"met", m.margins[i] > 0.0}});
  }
  ordered_json runs = ordered_json::array();
  for (const auto& s : m.scenarios) {
    runs.push_back({{"scenario", s.scenario}, {"status", s.metrics.status},
                    {"t_end", s.metrics.sim_seconds}, {"rmse_steady", Num(s.metrics.rmse_steady)},
                    {"rotor_usage_max", Num(s.metrics.rotor_usage_max)},
                    {"saturation_fraction", Num(s.metrics.saturation_fraction)},
                    {"tilt_max_deg", Num(s.metrics.tilt_max_deg)}});
  }
  return {{"margin", Num(m.margin)},
          {"ok", m.ok()},
          {"binding", m.margins.empty() ? "" : reqs[static_cast<std::size_t>(m.worst_requirement)].name},
          {"margins", margins},
          {"runs", runs}};
}

}  // namespace

std::string StressFingerprint(const StressInput& in) {
  const tune::TunerOptions o = StressOptionsOf(in);
  std::ostringstream fp;
  fp << "stress\n" << problem::SaveProblemString(in.problem) << "seed " << o.seed << " starts "
     << o.starts;
  for (const auto& s : o.stages) fp << " " << s.algorithm << ":" << s.evaluations;
  return Fingerprint(fp.str());
}

StressResult RunStress(const StressInput& in, tune::EvaluationLog* journal,
                       const std::atomic<bool>* stop, const tune::ProgressFn& progress) {
  const problem::Problem& p = in.problem;
  // Every rank of an MPI job runs this search alike, and the two member runs after it: a
  // member's scenarios may be split over the ranks (tune/problem_objective.cc).
  const cluster::ReplicatedScope replicated;
  StressResult r;
  r.problem_name = p.name;
  r.requirements = RequirementsOf(p);
  r.parameters = p.uncertainty.parameters;
  r.options = StressOptionsOf(in);
  ThrowIfAny(r.options.Validate("uncertainty.stress."));
  const tune::SearchSpace space(p.uncertainty.SearchParameters());
  const auto t0 = std::chrono::steady_clock::now();
  const auto requirements = r.requirements;
  // cost = the member's smallest margin (minimised); no constraints, so every point is
  // "feasible" and the tuner's order is the margin's. The margins per requirement ride in
  // `pareto` (journaled as numbers).
  const tune::ObjectiveFn fn = [&p, requirements](const Eigen::VectorXd& x, bool parallel_ok) {
    const assure::MemberOutcome m = EvaluateMember(p, requirements, x, 0, parallel_ok);
    tune::Evaluation e;
    e.cost = m.margin;
    e.feasible = true;
    e.pareto = m.margins;
    return e;
  };
  r.nominal_x = p.uncertainty.NominalMember();
  r.summary = tune::Tune(fn, space, r.nominal_x, r.options, journal, stop, progress);
  r.nominal = EvaluateMember(p, requirements, r.nominal_x, 0, true);
  r.worst_x = r.summary.best_x;
  r.worst = EvaluateMember(p, requirements, r.worst_x, 0, true);
  r.worst_problem = MemberProblem(p, r.worst_x, 0, "worst");
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::string StressJson(const StressResult& r) {
  ordered_json j;
  j["schema_version"] = 1;
  j["kind"] = "stress";
  j["problem"] = r.problem_name;
  j["version"] = QUADTUNE_VERSION;
  j["what_it_shows"] =
      "a worst-case search (falsification) over the declared class: a negative worst margin "
      "is a counterexample that worst.yaml replays; a positive one means only that this search "
      "found no violation, not that none exists";
  j["controller"] = r.worst_problem.controller.type;
  j["gains"] = internal::GainsJson(r.worst_problem.controller);
  j["seed"] = r.options.seed;
  j["threads"] = r.summary.threads;
  j["wall_seconds"] = r.wall_seconds;
  j["evaluations"] = r.summary.evaluations;
  j["replayed_from_journal"] = r.summary.replayed;
  j["interrupted"] = r.summary.interrupted;
  ordered_json stages = ordered_json::array();
  for (const auto& s : r.summary.stages) {
    stages.push_back({{"algorithm", s.algorithm}, {"evaluations", s.evaluations},
                      {"termination", s.termination}, {"best_margin", Num(s.best_cost)}});
  }
  j["stages"] = stages;
  ordered_json params = ordered_json::array();
  for (const auto& q : r.parameters) {
    params.push_back({{"name", q.name}, {"unit", q.unit}, {"min", q.min}, {"max", q.max},
                      {"distribution", q.distribution == assure::Distribution::kNormal ? "normal" : "uniform"},
                      {"nominal", q.Nominal()}});
  }
  j["parameters"] = params;
  ordered_json reqs = ordered_json::array();
  for (const auto& q : r.requirements) reqs.push_back(q.name);
  j["requirements"] = reqs;
  j["violated"] = r.violated();
  j["worst"] = {{"member", MemberJson(r.parameters, r.worst_x)},
                {"outcome", OutcomeJson(r.requirements, r.worst)},
                {"problem_file", "worst.yaml"}};
  j["nominal"] = {{"member", MemberJson(r.parameters, r.nominal_x)},
                  {"outcome", OutcomeJson(r.requirements, r.nominal)}};
  ordered_json convergence = ordered_json::array(), evals = ordered_json::array();
  double worst = std::numeric_limits<double>::infinity();
  const tune::SearchSpace space([&] {
    std::vector<tune::Parameter> ps;
    for (const auto& q : r.parameters) ps.push_back({.name = q.name, .block = q.name, .min = q.min, .max = q.max});
    return ps;
  }());
  int k = 0;
  for (const auto& h : r.summary.history) {
    const Eigen::VectorXd x = space.ToPhysical(h.u);
    if (h.evaluation.cost < worst) {
      worst = h.evaluation.cost;
      convergence.push_back({{"evaluation", k}, {"start", h.start}, {"stage", h.stage},
                             {"worst_margin", Num(worst)}});
    }
    evals.push_back({{"start", h.start}, {"index", h.index}, {"stage", h.stage},
                     {"member", std::vector<double>(x.data(), x.data() + x.size())},
                     {"margin", Num(h.evaluation.cost)}, {"margins", h.evaluation.pareto}});
    ++k;
  }
  j["convergence"] = convergence;
  j["evaluation_columns"] = {{"member", "parameters in the order of `parameters`"},
                             {"margins", "in the order of `requirements`"}};
  j["evaluations_list"] = evals;
  return j.dump(2) + "\n";
}

}  // namespace quadtune::app
