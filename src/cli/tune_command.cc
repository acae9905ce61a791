// quadtune tune PROBLEM [--out DIR] [--threads N] [--budget N] [--seed S] [--resume] [--quiet]

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <sstream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "certify/certificate.h"
#include "certify/quadratic.h"
#include "certify/verify.h"
#include "app/robust_tune.h"
#include "app/json_util.h"
#include "app/member.h"
#include "app/run_support.h"
#include "app/diagnose.h"
#include "app/tune_analysis.h"
#include "app/tuning_setup.h"
#include "app/work.h"
#include "cli/commands.h"
#include "cluster/cluster.h"
#include "common/text.h"
#include "cli/progress.h"
#include "report/metrics_json.h"
#include "report/output_dir.h"
#include "tune/journal.h"
#include "tune/problem_objective.h"

namespace quadtune::cli {

namespace {

using nlohmann::ordered_json;

struct TuneArgs {
  std::string problem_file;
  std::string gains_file;
  std::string out_dir;  ///< --out; empty: out/NAME/tune (DefaultOutDir)
  long long threads = 0;
  long long budget = 0;
  std::string seed;
  bool resume = false;
  bool quiet = false;
  bool no_report = false;
  bool force = false;  ///< --force: replace an earlier run in --out
};

using app::internal::GainsJson;
using app::internal::Num;

ordered_json StageJson(const tune::StageResult& s) {
  return {{"algorithm", s.algorithm},
          {"evaluations", s.evaluations},
          {"termination", s.termination},
          {"best_cost", Num(s.best_cost)}};
}

int RunTune(TuneArgs a, Context& ctx) {
  problem::Problem p = LoadProblemWithGains(a.problem_file, a.gains_file);
  if (a.out_dir.empty()) a.out_dir = DefaultOutDir(p.name, "tune");
  if (!p.tuning.present) {
    throw InputError(a.problem_file + ": tuning: missing section; `quadtune tune` needs "
                     "tuning: {gains, goals} (see problems/quad_450.yaml)");
  }
  tune::TunerOptions options = p.tuning.tuner;
  options.threads = CheckedThreads(a.threads);
  if (const auto seed = ParseSeed(a.seed)) options.seed = *seed;
  if (a.budget != 0) app::ScaleStagesToBudget(a.budget, "--budget", &options);
  // Robust tuning runs every member of its set at each evaluation (the first round's set:
  // the drawn members and the nominal problem; later rounds only add to it).
  const long long members = p.tuning.robust ? 1LL + p.tuning.robust->members : 1LL;
  const auto evaluations = static_cast<long long>(app::TunerEvaluations(options));
  app::RefuseAbsurdWork(
      app::EstimateWork(p, static_cast<double>(evaluations) * static_cast<double>(members),
                        std::to_string(evaluations) + " evaluations" +
                            (members > 1 ? " x " + std::to_string(members) + " members" : "")),
      "quadtune tune");
  const std::unique_ptr<app::TuningSetup> setup = app::TuningSetup::Make(p, a.gains_file);
  const tune::SearchSpace& space = setup->space();
  const Eigen::VectorXd& x0 = setup->x0();
  cost::ObjectiveProblem& objective = setup->objective();
  const certify::CertificateGoal* goal = setup->certificate_goal();
  const tune::ObjectiveFn& fn = setup->fn();

  std::vector<std::string> owns = {"tune.json", "journal.jsonl", "gains.yaml", "metrics.json",
                                   "certificate.json", "lyapunov.csv", "certificate_quadratic.json"};
  for (int r = 1; p.tuning.robust && r < p.tuning.robust->rounds; ++r) {
    owns.push_back("journal_round" + std::to_string(r) + ".jsonl");  // app/robust_tune.cc
  }
  for (std::size_t i = 0; i < p.scenarios.size(); ++i) {  // the tuned gains' traces
    owns.push_back(i == 0 ? "trace.csv" : "trace_" + p.scenarios[i].name + ".csv");
  }
  // In an MPI job every rank runs the search (each batch of points split over the ranks,
  // tune/tuner.cc) and rank 0 alone takes the directory and writes (docs/cluster.md).
  std::optional<report::OutputDir> taken;
  TakeRunDirectory(&taken, a.out_dir,
                   {.owns = owns,
                    .resume = a.resume,
                    .force = a.force,
                    .inputs = {a.problem_file, a.gains_file},
                    .command = "quadtune tune"});
  const auto out_file = [&a](const std::string& name) {
    return (std::filesystem::path(a.out_dir) / name).string();
  };
  const bool quiet = a.quiet || !cluster::IsWriter();
  std::ostringstream fp;
  fp << problem::SaveProblemString(p) << "seed " << options.seed << " starts " << options.starts;
  for (const auto& s : options.stages) fp << " " << s.algorithm << ":" << s.evaluations;
  const auto t_start = std::chrono::steady_clock::now();
  tune::TuneSummary summary;
  std::optional<app::RobustTuneResult> robust;
  {
    StopOnSigint sigint;
    if (p.tuning.robust) {
      // Rounds of tune-then-stress over the uncertainty class; the goals below are then judged
      // on the final tuning set (the problem's scenarios and the members added).
      app::RobustTuneInput in{.problem = &p, .options = options, .journal_dir = a.out_dir,
                              .resume = a.resume, .fingerprint = fp.str(), .certificate = goal};
      robust = app::RunRobustTune(in, sigint.stop(), ConsoleProgress(quiet, "best"));
      summary = robust->summary;
      objective.scenarios = robust->scenarios;
      objective.objective.over_scenarios = cost::OverScenarios::kWorst;
    } else {
      tune::JsonlJournal journal(out_file("journal.jsonl"), a.resume, app::Fingerprint(fp.str()));
      summary = tune::Tune(fn, space, x0, options, &journal, sigint.stop(),
                           ConsoleProgress(quiet, "best"));
    }
  }
  EndConsoleProgress(quiet);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  // The tuned gains, both gain sets evaluated once more for the goal comparison, and the
  // sensitivity runs around the optimum (app/tune_analysis.h). In an MPI job every rank takes
  // part (their scenarios and runs split over the ranks, results gathered bit for bit).
  control::ControllerSpec best = p.controller;
  space.Apply(summary.best_x, &best);
  cost::ObjectiveResult tuned_full, initial_full;
  tune::Evaluation initial_eval;
  std::vector<app::ParameterSensitivity> sensitivity;
  {
    const cluster::ReplicatedScope replicated;
    (void)tune::EvaluateGains(objective, best, true, &tuned_full, goal);
    initial_eval = tune::EvaluateGains(objective, p.controller, true, &initial_full, goal);
    sensitivity = app::GoalSensitivities(objective, p.controller, space, summary.best_x);
  }
  // The other ranks' part ends here: what follows (the certificates, the files) is rank 0's
  // alone and needs no other rank.
  if (!cluster::IsWriter()) return summary.interrupted ? 130 : kExitOk;
  report::OutputDir& dir = *taken;
  // The tuned gains' certificates (DOB-DSC): Theorem 1 as `quadtune verify` would write it, in
  // the mode of a Theorem 1 goal, else the problem's certify: mode; with a quadratic goal also
  // the quadratic certificate as `quadtune verify --theorem quadratic` writes it (the full
  // search, of which the goal's search is a prefix; its verdict is the one tune.json reports).
  std::optional<certify::Certificate> cert;
  std::optional<certify::QuadraticCertificate> quadratic;
  if (best.type == "dob_dsc") {
    certify::VerifyInput in = problem::VerifyInputOf(p, summary.threads);
    in.gains = best.dob_dsc;
    if (goal != nullptr && goal->theorem == certify::Theorem::kTheorem1) in.options = goal->theorem1;
    try {
      cert = certify::Verify(in);
    } catch (const InputError& e) {
      ctx.err << "quadtune tune: the tuned gains were not verified by Theorem 1: " << e.what() << "\n";
    }
    if (goal != nullptr && goal->theorem == certify::Theorem::kQuadratic) {
      try {
        quadratic = certify::VerifyQuadratic(in, certify::QuadraticOptions{});
        // The goal's stopped search proved these gains during the search; the full search
        // ends at another N whose proof may, rarely, fail. Then the goal's proof is the
        // certificate (a proof with either N is a proof).
        if (quadratic->verdict != "certified") {
          certify::QuadraticCertificate stopped = certify::VerifyQuadratic(in, goal->quadratic);
          if (stopped.verdict == "certified") {
            stopped.notes.push_back("proved with the tuning goal's search (stopped at the first "
                                    "proving candidate); the full search's N did not prove");
            quadratic = std::move(stopped);
          }
        }
      } catch (const InputError& e) {
        ctx.err << "quadtune tune: the tuned gains were not verified by the quadratic certificate: "
                << e.what() << "\n";
      }
    }
  }
  const bool quadratic_goal = goal != nullptr && goal->theorem == certify::Theorem::kQuadratic;
  // Why no point is feasible (empty when one is): the hard goals, and the certificate goal.
  std::string certificate_failure;
  if (!summary.feasible && goal != nullptr) {
    if (quadratic_goal && quadratic && quadratic->verdict != "certified") {
      certificate_failure = "the quadratic certificate does not prove the tuned gains: " + quadratic->explanation;
    } else if (quadratic_goal && !quadratic) {
      certificate_failure = "the quadratic certificate of the tuned gains could not be computed";
    } else if (!quadratic_goal && cert && cert->verdict != "certified") {
      certificate_failure = "Theorem 1 (" + std::string(certify::ToString(cert->mode)) +
                            ") does not certify the tuned gains: " + cert->explanation;
    } else if (!quadratic_goal && !cert) {
      certificate_failure = "Theorem 1 could not be checked for the tuned gains";
    }
  }
  const std::vector<std::string> infeasibility =
      summary.feasible ? std::vector<std::string>() : app::ExplainInfeasible(p, tuned_full, certificate_failure);

  ordered_json j;
  j["problem"] = p.name;
  j["version"] = QUADTUNE_VERSION;
  j["controller"] = p.controller.type;
  j["seed"] = options.seed;
  j["threads"] = summary.threads;
  j["wall_seconds"] = wall;
  j["evaluations"] = summary.evaluations;
  j["replayed_from_journal"] = summary.replayed;
  j["interrupted"] = summary.interrupted;
  j["stages"] = ordered_json::array();
  for (const auto& s : summary.stages) j["stages"].push_back(StageJson(s));
  j["best_cost"] = Num(summary.best_cost);
  j["initial_cost"] = Num(initial_eval.cost);
  j["feasible"] = summary.feasible;
  j["infeasibility"] = infeasibility;  // empty when feasible
  // certified: the verdict of the goal's certificate (certificate_quadratic.json for a quadratic
  // goal, else certificate.json); null for a law neither theorem covers.
  j["certified"] = quadratic_goal ? (quadratic ? ordered_json(quadratic->verdict == "certified") : ordered_json())
                   : cert         ? ordered_json(cert->verdict == "certified")
                                  : ordered_json();
  if (cert) {
    j["certificate"] = {{"verdict", cert->verdict},
                        {"mode", std::string(certify::ToString(cert->mode))},
                        {"goal", goal != nullptr && !quadratic_goal},
                        {"margin", Num(certify::CertificateMargin(*cert))},
                        {"mu_0", Num(cert->theorem.mu_0)},
                        {"position_bound", Num(cert->theorem.position_bound)},
                        {"explanation", cert->explanation}};
  }
  if (quadratic) {
    const bool ok = quadratic->verdict == "certified";
    j["certificate_quadratic"] = {{"verdict", quadratic->verdict},
                                  {"goal", true},
                                  {"margin", Num(certify::QuadraticMargin(*quadratic))},
                                  {"level", Num(quadratic->level)},
                                  {"ultimate_e_p_bound", ok ? Num(quadratic->e_p_ultimate_bound.maxCoeff()) : ordered_json()},
                                  {"time_to_ultimate", ok ? Num(quadratic->time_to_ultimate) : ordered_json()},
                                  {"explanation", quadratic->explanation}};
  }
  j["best_gains"] = GainsJson(best);
  j["initial_gains"] = GainsJson(p.controller);
  ordered_json goals = ordered_json::array();
  for (std::size_t i = 0; i < tuned_full.goals.size(); ++i) {
    const auto& g = tuned_full.goals[i];
    const auto& g0 = initial_full.goals[i];
    goals.push_back({{"metric", g.metric},
                     {"target", g.target},
                     {"hard", g.hard},
                     {"initial", Num(g0.value)},
                     {"tuned", Num(g.value)},
                     {"initial_normalized", Num(g0.normalized)},
                     {"tuned_normalized", Num(g.normalized)},
                     {"margin", Num(1.0 - g.normalized)},
                     {"met", g.met}});
  }
  j["goals"] = goals;
  ordered_json structural = ordered_json::array();
  const auto names = tune::StructuralConstraintNames(best);
  const auto values = tune::StructuralConstraints(best);
  for (std::size_t i = 0; i < names.size(); ++i) {
    structural.push_back({{"name", names[i]}, {"g", values[i]}, {"holds", values[i] < 0.0}});
  }
  j["theorem_structural_conditions"] = structural;
  ordered_json params = ordered_json::array();
  for (int i = 0; i < space.size(); ++i) {
    const auto& q = space.parameters()[static_cast<std::size_t>(i)];
    const double x = summary.best_x[i];
    const double tol = 1e-6 * (q.max - q.min);
    params.push_back({{"name", q.name},
                      {"min", q.min},
                      {"max", q.max},
                      {"scale", q.log ? "log" : "linear"},
                      {"initial", x0[i]},
                      {"tuned", x},
                      {"at_bound", x <= q.min + tol || x >= q.max - tol}});
  }
  j["parameters"] = params;
  // Sensitivity of each goal to each tuned gain around the optimum (app/tune_analysis.h).
  {
    ordered_json rows = ordered_json::array();
    for (const app::ParameterSensitivity& r : sensitivity) {
      ordered_json row = {{"parameter", r.parameter}, {"value", r.value}, {"step", r.step}};
      if (!r.evaluated) {
        row["goals"] = nullptr;
      } else {
        ordered_json g = ordered_json::array();
        for (const auto& k : r.goals) {
          g.push_back({{"metric", k.metric}, {"hard", k.hard}, {"per_step", Num(k.per_step)}});
        }
        row["goals"] = g;
      }
      rows.push_back(row);
    }
    j["sensitivity"] = rows;
  }
  ordered_json starts = ordered_json::array();
  for (const auto& s : summary.starts) {
    ordered_json st = {{"seed", s.seed},
                       {"evaluations", s.evaluations},
                       {"best_cost", Num(s.best_cost)},
                       {"feasible", s.feasible},
                       {"stages", ordered_json::array()}};
    for (const auto& r : s.stages) st["stages"].push_back(StageJson(r));
    starts.push_back(st);
  }
  j["starts"] = starts;
  ordered_json pareto = ordered_json::array();
  for (const auto* r : app::ParetoFront(summary.history)) {
    control::ControllerSpec spec = p.controller;
    space.Apply(space.ToPhysical(r->u), &spec);
    pareto.push_back({{"rmse_steady", r->evaluation.pareto[0]},
                      {"torque_abs_max", r->evaluation.pareto[1]},
                      {"thrust_max", r->evaluation.pareto[2]},
                      {"mu_0", r->evaluation.pareto.size() > 3 ? Num(r->evaluation.pareto[3])
                                                               : ordered_json()},
                      {"cost", Num(r->evaluation.cost)},
                      {"gains", GainsJson(spec)}});
  }
  j["pareto"] = pareto;
  ordered_json convergence = ordered_json::array();
  for (const app::ConvergencePoint& c : app::Convergence(summary.history)) {
    convergence.push_back({{"start", c.start}, {"index", c.index}, {"stage", c.stage},
                           {"best_cost", c.best_cost}});
  }
  j["convergence"] = convergence;
  if (robust) j["robust"] = ordered_json::parse(app::RobustRoundsJson(*robust, p.uncertainty.parameters));

  std::vector<report::ScenarioMetrics> runs;
  for (const auto& s : tuned_full.scenarios) runs.push_back({s.scenario, s.metrics, 0, 0});
  dir.Stage("tune.json", j.dump(2) + "\n");
  if (cert) {
    dir.Stage("certificate.json", certify::CertificateJson(*cert));
    dir.Stage("lyapunov.csv", LyapunovCsv(*cert));
  }
  if (quadratic) dir.Stage("certificate_quadratic.json", certify::QuadraticCertificateJson(*quadratic));
  dir.Stage("gains.yaml", "# Tuned by quadtune " QUADTUNE_VERSION " from " + p.source_file +
                              "\n" + problem::SaveGainsString(best));
  dir.Stage("metrics.json", report::MetricsJson(p.name, best.type, runs));
  problem::Problem tuned_problem = p;
  tuned_problem.controller = best;
  dir.Stage("problem.yaml", problem::SaveProblemString(tuned_problem));
  for (const app::TracedRun& t : app::RunWithTraces(tuned_problem)) dir.Stage(t.trace_file, t.trace_csv);
  dir.Commit();

  ctx.out << "quadtune tune " << p.name << ": " << summary.evaluations << " evaluations ("
          << summary.replayed << " from the journal), " << summary.threads << " threads, "
          << wall << " s" << (summary.interrupted ? ", INTERRUPTED (resume with --resume)" : "")
          << "\n";
  for (const auto& s : summary.stages) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "  stage %-14s %6d evaluations  best %.6g  (%s)\n",
                  s.algorithm.c_str(), s.evaluations, s.best_cost, s.termination.c_str());
    ctx.out << buf;
  }
  char buf[256];
  if (robust) {
    for (const auto& rr : robust->rounds) {
      std::snprintf(buf, sizeof buf,
                    "  robust round %d: %d members, %d scenarios, cost %.6g%s; worst margin "
                    "%.4g -> %.4g%s\n",
                    rr.round, rr.members, rr.scenarios, rr.cost, rr.feasible ? "" : " (infeasible)",
                    rr.worst_margin_before, rr.worst_margin_after,
                    rr.violated_after ? " (violated: its worst member joins the set)" : " (no violation found)");
      ctx.out << buf;
    }
  }
  std::snprintf(buf, sizeof buf, "  cost %.6g -> %.6g (%s)\n", initial_eval.cost,
                summary.best_cost, summary.feasible ? "feasible" : "NOT FEASIBLE");
  ctx.out << buf;
  for (std::size_t i = 0; i < tuned_full.goals.size(); ++i) {
    const auto& g = tuned_full.goals[i];
    std::snprintf(buf, sizeof buf, "  %-4s %-24s %.6g -> %.6g (target %.4g)%s\n",
                  g.hard ? "hard" : "soft", g.metric.c_str(), initial_full.goals[i].value,
                  g.value, g.target, g.met ? "" : "  NOT MET");
    ctx.out << buf;
  }
  if (!summary.feasible) {
    ctx.out << "  Why no point is feasible (the least-violating gains, written to " << a.out_dir << "):\n";
    for (const std::string& line : infeasibility) ctx.out << "    " << line << "\n";
  }
  if (cert) {
    // The verdict on its line, then each reason wrapped on lines of its own (as verify).
    ctx.out << "  certificate (" << certify::ToString(cert->mode) << "): " << cert->verdict
            << (goal != nullptr && !quadratic_goal ? " (a hard goal)" : "") << "\n";
    if (cert->reasons.empty()) {
      ctx.out << WrapText(cert->explanation, "    ", "      ");
    } else {
      for (const std::string& r : cert->reasons) ctx.out << WrapText(r, "    ", "      ");
    }
  }
  if (quadratic) {
    ctx.out << "  quadratic certificate (a hard goal): " << certify::QuadraticSummary(*quadratic);
  }
  ctx.out << "wrote " << dir.File("tune.json") << ", " << dir.File("gains.yaml")
          << (cert ? ", " + dir.File("certificate.json") : std::string())
          << (quadratic ? ", " + dir.File("certificate_quadratic.json") : std::string()) << "\n";
  WriteReportAfterRun(a.out_dir, a.no_report, ctx);
  // Exit code 1 (a negative answer, as verify's "not certified"): no evaluated point met every
  // hard goal; the files still hold the least-violating point and say so.
  if (summary.interrupted) return 130;
  return summary.feasible ? kExitOk : kExitNegative;
}

}  // namespace

void AddTuneCommand(CLI::App& app, Context& ctx) {
  auto args = std::make_shared<TuneArgs>();
  CLI::App* cmd = app.add_subcommand(
      "tune",
      "Tune the gains of PROBLEM's controller: the stages of its tuning: section (NLopt global\n"
      "and local algorithms, then Ceres) from seeded starts, minimising the soft goals subject\n"
      "to the hard goals and the structural conditions of Theorem 1. Writes DIR/tune.json,\n"
      "DIR/gains.yaml (for simulate/verify --gains), DIR/metrics.json, DIR/problem.yaml, the tuned\n"
      "gains' DIR/trace.csv (trace_<name>.csv for the other scenarios) and the append-only\n"
      "DIR/journal.jsonl. Ctrl-C stops and writes the best so far (exit code 130).\n"
      "Exit code 0: feasible gains found; 1: no point met every hard goal; 2: bad input.");
  cmd->add_option("PROBLEM", args->problem_file, "Problem file with a tuning: section")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--gains", args->gains_file, "Start from these gains instead of the problem's")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out_dir, "Run directory (default out/NAME/tune, NAME the problem's name)");
  cmd->add_option("--threads", args->threads, "Threads (0: all cores); results do not depend on it")
      ->capture_default_str();
  cmd->add_option("--budget", args->budget,
                  "Most closed-loop evaluations in all (stages scaled to fit); 0: the problem's");
  cmd->add_option("--seed", args->seed, "Seed of every random choice (default: the problem's)");
  cmd->add_flag("--resume", args->resume,
                "Continue the interrupted run in --out from its journal (same problem and seed)");
  cmd->add_flag("--quiet", args->quiet, "No progress output");
  AddNoReportFlag(cmd, &args->no_report);
  AddForceFlag(cmd, &args->force);
  cmd->callback([&ctx, args] {
    ctx.distributed = true;  // each batch of points is split over the ranks of an MPI job
    ctx.action = [&ctx, args] { return RunTune(*args, ctx); };
  });
}

}  // namespace quadtune::cli
