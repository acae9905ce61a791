#include "app/robust_tune.h"

#include <cmath>
#include <filesystem>

#include "app/json_util.h"

#include "app/run_support.h"
#include "cluster/cluster.h"
#include "common/random.h"
#include "tune/journal.h"
#include "tune/problem_objective.h"

namespace quadtune::app {

namespace {

using nlohmann::ordered_json;

using internal::Num;

/// Member scenarios renamed "<scenario>_m<tag>" so that every name of the tuning set is unique.
void AppendMember(const problem::Problem& p, const Eigen::VectorXd& x, std::uint64_t noise_stream,
                  const std::string& tag, std::vector<scenario::Scenario>* set) {
  for (auto s : assure::MemberScenarios(p.scenarios, p.uncertainty, x, noise_stream)) {
    s.name += "_m" + tag;
    set->push_back(std::move(s));
  }
}

/// Stress of `spec` with the class's stress stages scaled to `budget` and the class's seed: a
/// function of the gains only, so "after" of round r is "before" of round r + 1.
StressResult StressOf(const problem::Problem& p, const control::ControllerSpec& spec, int budget,
                      int threads) {
  StressInput in;
  in.problem = p;
  in.problem.controller = spec;
  in.threads = threads;
  in.budget = budget;
  return RunStress(in, nullptr, nullptr, nullptr);
}

}  // namespace

RobustTuneResult RunRobustTune(const RobustTuneInput& in, const std::atomic<bool>* stop,
                               const tune::ProgressFn& progress) {
  const problem::Problem& p = *in.problem;
  QUADTUNE_DEMAND(p.tuning.robust.has_value() && p.uncertainty.present);
  const problem::RobustSpec& rs = *p.tuning.robust;
  RobustTuneResult r;
  const tune::SearchSpace space(p.tuning.parameters);
  r.x0 = space.Extract(p.controller);
  // The first round's set: the problem's scenarios and K drawn members.
  r.scenarios = p.scenarios;
  for (int i = 0; i < rs.members; ++i) {
    const Eigen::VectorXd x = p.uncertainty.DrawMember(rs.seed, static_cast<std::uint64_t>(i));
    const std::uint64_t noise =
        p.uncertainty.vary_noise_seeds ? (SplitSeed(rs.seed ^ 0x726F62ull, static_cast<std::uint64_t>(i)) | 1u) : 0;
    AppendMember(p, x, noise, std::to_string(i), &r.scenarios);
  }
  int members = rs.members;
  Eigen::VectorXd x = r.x0;
  control::ControllerSpec current = p.controller;
  double before = StressOf(p, current, rs.stress_budget, in.options.threads).worst.margin;
  int total_evaluations = 0, total_replayed = 0;
  for (int round = 0; round < rs.rounds; ++round) {
    cost::ObjectiveProblem objective{p.airframe, r.scenarios, p.simulation, p.metrics,
                                     p.tuning.objective};
    objective.objective.over_scenarios = cost::OverScenarios::kWorst;
    const tune::ObjectiveFn fn =
        tune::MakeProblemObjective(objective, p.controller, space, in.certificate);
    const std::string journal_name = round == 0 ? "journal.jsonl"
                                                : "journal_round" + std::to_string(round) + ".jsonl";
    // A round's fingerprint: the run's and the round's tuning set.
    std::string set_text;
    for (const auto& s : r.scenarios) set_text += s.name + ";";
    // A run killed before this round began has no journal for it yet: the round then starts
    // afresh (round 0's journal must exist, as for any resumed tune).
    const std::string journal_path = in.journal_dir + "/" + journal_name;
    // In an MPI job every rank must see the same answer: none has created this round's file
    // before all have looked (rank 0 creates it inside JsonlJournal, after its own barrier).
    cluster::Barrier();
    const bool resume_round = in.resume && (round == 0 || std::filesystem::exists(journal_path));
    tune::JsonlJournal journal(journal_path, resume_round,
                               Fingerprint(in.fingerprint + "|round " + std::to_string(round) +
                                           "|" + set_text));
    tune::TuneSummary summary = tune::Tune(fn, space, x, in.options, &journal, stop, progress);
    total_evaluations += summary.evaluations;
    total_replayed += summary.replayed;
    x = summary.best_x;
    space.Apply(x, &current);
    RobustRound rr;
    rr.round = round;
    rr.members = members;
    rr.scenarios = static_cast<int>(r.scenarios.size());
    rr.evaluations = summary.evaluations;
    rr.cost = summary.best_cost;
    rr.feasible = summary.feasible;
    rr.worst_margin_before = before;
    const bool interrupted = summary.interrupted;
    r.summary = std::move(summary);
    if (interrupted) {
      rr.worst_margin_after = std::nan("");
      r.rounds.push_back(rr);
      break;
    }
    const StressResult st = StressOf(p, current, rs.stress_budget, in.options.threads);
    rr.worst_margin_after = st.worst.margin;
    rr.binding_after = st.requirements[static_cast<std::size_t>(st.worst.worst_requirement)].name;
    rr.violated_after = st.violated();
    rr.worst_member = st.worst_x;
    r.rounds.push_back(rr);
    before = st.worst.margin;
    if (!st.violated()) {
      r.stopped_clean = true;
      break;
    }
    // The counterexample joins the tuning set (with the scenarios' own noise seeds, as stress
    // ran it).
    AppendMember(p, st.worst_x, 0, "w" + std::to_string(round), &r.scenarios);
    ++members;
  }
  r.summary.evaluations = total_evaluations;
  r.summary.replayed = total_replayed;
  return r;
}

std::string RobustRoundsJson(const RobustTuneResult& r,
                             const std::vector<assure::UncertainParameter>& params) {
  ordered_json rounds = ordered_json::array();
  for (const auto& rr : r.rounds) {
    ordered_json member = ordered_json::object();
    for (std::size_t i = 0; i < params.size() && static_cast<Eigen::Index>(i) < rr.worst_member.size(); ++i) {
      member[params[i].name] = rr.worst_member[static_cast<Eigen::Index>(i)];
    }
    rounds.push_back({{"round", rr.round},
                      {"members", rr.members},
                      {"scenarios", rr.scenarios},
                      {"evaluations", rr.evaluations},
                      {"cost", Num(rr.cost)},
                      {"feasible", rr.feasible},
                      {"worst_margin_before", Num(rr.worst_margin_before)},
                      {"worst_margin_after", Num(rr.worst_margin_after)},
                      {"binding_after", rr.binding_after},
                      {"violated_after", rr.violated_after},
                      {"worst_member_after", member}});
  }
  ordered_json j = {{"rounds", rounds},
                    {"stopped_clean", r.stopped_clean},
                    {"final_scenarios", static_cast<int>(r.scenarios.size())},
                    {"note", "worst margins are stress searches (falsification), not proofs; "
                             "judge the result with stress and guarantee runs whose seeds the "
                             "tuning never saw"}};
  return j.dump();
}

}  // namespace quadtune::app
