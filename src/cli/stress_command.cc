// quadtune stress PROBLEM [--gains F] [--out DIR] [--budget N] [--threads N] [--seed S]
//                        [--resume] [--quiet] [--no-report]
// Parses, calls app::RunStress, writes the run directory, prints, sets the exit code.
#include <cstdio>
#include <filesystem>
#include <optional>

#include <CLI/CLI.hpp>

#include "app/stress.h"
#include "app/work.h"
#include "cli/commands.h"
#include "cluster/cluster.h"
#include "cli/progress.h"
#include "report/output_dir.h"
#include "tune/journal.h"

namespace quadtune::cli {

namespace {

struct StressArgs {
  std::string problem_file, gains_file, out_dir;  ///< --out; empty: out/NAME/stress (DefaultOutDir)
  long long threads = 0;
  long long budget = 0;
  std::string seed;
  bool resume = false, quiet = false, no_report = false, force = false;
};

int RunStressCommand(StressArgs a, Context& ctx) {
  app::StressInput in;
  in.problem = LoadProblemWithGains(a.problem_file, a.gains_file);
  if (a.out_dir.empty()) a.out_dir = DefaultOutDir(in.problem.name, "stress");
  (void)app::RequirementsOf(in.problem);  // the section must exist before a directory is made
  in.threads = CheckedThreads(a.threads);
  if (a.budget != 0) in.budget = a.budget;
  in.seed = ParseSeed(a.seed);
  const std::string fingerprint = app::StressFingerprint(in);  // validates --budget
  const auto members = static_cast<long long>(app::TunerEvaluations(app::StressOptionsOf(in)));
  app::RefuseAbsurdWork(app::EstimateWork(in.problem, static_cast<double>(members),
                                          std::to_string(members) + " members"),
                        "quadtune stress");

  // In an MPI job every rank runs the search and rank 0 alone takes the directory and writes
  // (docs/cluster.md); the search's batches are split over the ranks (tune/tuner.cc).
  std::optional<report::OutputDir> taken;
  TakeRunDirectory(&taken, a.out_dir,
                   {.owns = {"stress.json", "journal.jsonl", "worst.yaml", "metrics.json",
                             "nominal.yaml", "trace.csv"},
                    .owns_patterns = {"trace_*.csv"},
                    .resume = a.resume,
                    .force = a.force,
                    .inputs = {a.problem_file, a.gains_file},
                    .command = "quadtune stress"});
  const bool quiet = a.quiet || !cluster::IsWriter();
  tune::JsonlJournal journal((std::filesystem::path(a.out_dir) / "journal.jsonl").string(),
                             a.resume, fingerprint);
  StopOnSigint sigint;
  const app::StressResult r =
      app::RunStress(in, &journal, sigint.stop(), ConsoleProgress(quiet, "worst margin"));
  EndConsoleProgress(quiet);
  if (!cluster::IsWriter()) return r.summary.interrupted ? 130 : kExitOk;
  report::OutputDir& dir = *taken;

  dir.Stage("stress.json", app::StressJson(r));
  dir.Stage("worst.yaml", "# The worst member found by quadtune stress " QUADTUNE_VERSION " on " +
                              in.problem.source_file + "; replay: quadtune simulate worst.yaml\n" +
                              problem::SaveProblemString(r.worst_problem));
  // The worst member's runs, as `quadtune simulate worst.yaml` writes them (and its report).
  std::vector<report::ScenarioMetrics> runs;
  for (const auto& t : app::RunWithTraces(r.worst_problem)) {
    dir.Stage(t.trace_file, t.trace_csv);
    runs.push_back(t.metrics);
  }
  dir.Stage("metrics.json", report::MetricsJson(r.worst_problem.name, r.worst_problem.controller.type, runs));
  dir.Stage("problem.yaml", problem::SaveProblemString(r.worst_problem));
  // The problem as written (the nominal member) with the same gains: the report overlays it.
  dir.Stage("nominal.yaml", problem::SaveProblemString(app::MemberProblem(
                                in.problem, in.problem.uncertainty.NominalMember(), 0, "nominal")));
  dir.Commit();

  char buf[512];
  ctx.out << "quadtune stress " << in.problem.name << ": " << r.summary.evaluations
          << " members (" << r.summary.replayed << " from the journal), " << r.summary.threads
          << " threads, " << r.wall_seconds << " s"
          << (r.summary.interrupted ? ", INTERRUPTED (resume with --resume)" : "") << "\n";
  std::snprintf(buf, sizeof buf, "  nominal member: margin %.6g (%s)\n", r.nominal.margin,
                r.requirements[static_cast<std::size_t>(r.nominal.worst_requirement)].name.c_str());
  ctx.out << buf;
  std::snprintf(buf, sizeof buf, "  worst member:   margin %.6g (%s)%s\n", r.worst.margin,
                r.requirements[static_cast<std::size_t>(r.worst.worst_requirement)].name.c_str(),
                r.violated() ? "  VIOLATED: a counterexample" : "");
  ctx.out << buf;
  for (std::size_t i = 0; i < r.parameters.size(); ++i) {
    std::snprintf(buf, sizeof buf, "    %-36s %.6g %s  (box [%.4g, %.4g])\n",
                  r.parameters[i].name.c_str(), r.worst_x[static_cast<Eigen::Index>(i)],
                  r.parameters[i].unit.c_str(), r.parameters[i].min, r.parameters[i].max);
    ctx.out << buf;
  }
  ctx.out << (r.violated() ? "  the class holds a member that violates a requirement"
                           : "  no violation found: a search result, not a proof")
          << "\nwrote " << dir.File("stress.json") << ", " << dir.File("worst.yaml") << "\n";
  WriteReportAfterRun(a.out_dir, a.no_report, ctx);
  if (r.summary.interrupted) return 130;
  return r.violated() ? kExitNegative : kExitOk;
}

}  // namespace

void AddStressCommand(CLI::App& app, Context& ctx) {
  auto args = std::make_shared<StressArgs>();
  CLI::App* cmd = app.add_subcommand(
      "stress",
      "Search PROBLEM's uncertainty: class for the member with the smallest requirement margin\n"
      "(falsification: NLopt global then local stages, seeded, in parallel). Writes\n"
      "DIR/stress.json, DIR/worst.yaml (the worst member as a problem, for simulate), its\n"
      "traces and metrics, and the append-only DIR/journal.jsonl. Ctrl-C stops (exit 130).\n"
      "Exit code 0: no violation found (not a proof); 1: a member violates a requirement;\n"
      "2: bad input.");
  cmd->add_option("PROBLEM", args->problem_file, "Problem file with an uncertainty: section")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--gains", args->gains_file, "Stress these gains instead of the problem's")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out_dir, "Run directory (default out/NAME/stress, NAME the problem's name)");
  cmd->add_option("--threads", args->threads, "Threads (0: all cores); results do not depend on it")
      ->capture_default_str();
  cmd->add_option("--budget", args->budget,
                  "Most members evaluated in all (stages scaled to fit); 0: the problem's");
  cmd->add_option("--seed", args->seed, "Seed of the search (default: uncertainty.stress.seed)");
  cmd->add_flag("--resume", args->resume, "Continue the interrupted run in --out from its journal");
  cmd->add_flag("--quiet", args->quiet, "No progress output");
  AddNoReportFlag(cmd, &args->no_report);
  AddForceFlag(cmd, &args->force);
  cmd->callback([&ctx, args] {
    ctx.distributed = true;  // every rank runs the search; rank 0 writes
    ctx.action = [&ctx, args] { return RunStressCommand(*args, ctx); };
  });
}

}  // namespace quadtune::cli
