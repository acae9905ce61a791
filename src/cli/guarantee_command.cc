// quadtune guarantee PROBLEM [--gains F] [--out DIR] [--epsilon E] [--beta B]
//                           [--violations K] [--seed S] [--threads N] [--no-report]
// Parses, calls app::RunGuarantee, writes the run directory, prints, sets the exit code.
#include <cstdio>
#include <optional>

#include <CLI/CLI.hpp>

#include "app/guarantee.h"
#include "cluster/cluster.h"
#include "cli/commands.h"
#include "report/output_dir.h"

namespace quadtune::cli {

namespace {

/// Counterexample files written at most (all violations are listed in guarantee.json).
constexpr std::size_t kMaxViolationFiles = 20;

struct GuaranteeArgs {
  std::string problem_file, gains_file, out_dir;  ///< --out; empty: out/NAME/guarantee (DefaultOutDir)
  long long threads = 0;
  std::optional<double> epsilon, beta;
  std::optional<long long> violations;
  std::string seed;
  bool no_report = false;
  bool force = false;  ///< --force: replace an earlier run in --out
};

int RunGuaranteeCommand(GuaranteeArgs a, Context& ctx) {
  app::GuaranteeInput in;
  in.problem = LoadProblemWithGains(a.problem_file, a.gains_file);
  if (a.out_dir.empty()) a.out_dir = DefaultOutDir(in.problem.name, "guarantee");
  in.threads = CheckedThreads(a.threads);
  in.epsilon = a.epsilon;
  in.beta = a.beta;
  if (a.violations) {
    if (*a.violations < 0 || *a.violations > 1000) {
      throw InputError("--violations: expected 0 <= k <= 1000, got " + std::to_string(*a.violations));
    }
    in.violations = static_cast<int>(*a.violations);
  }
  in.seed = ParseSeed(a.seed);
  // The members are distributed over the ranks of an MPI job (docs/cluster.md); rank 0 alone
  // takes the directory, writes and prints. Its directory checks come before the work, and the
  // other ranks learn of a refusal before they start.
  (void)app::PlanGuarantee(in);  // every check of the request before the directory and the work
  std::optional<report::OutputDir> taken;
  TakeRunDirectory(&taken, a.out_dir,
                   {.owns = {"guarantee.json", "worst.yaml", "metrics.json", "nominal.yaml",
                             "trace.csv"},
                    .owns_patterns = {"trace_*.csv", "violation_member_*.yaml"},
                    .force = a.force,
                    .inputs = {a.problem_file, a.gains_file},
                    .command = "quadtune guarantee"});
  if (!cluster::IsWriter()) {  // its share of the members; nothing written or printed
    const app::GuaranteeResult r = app::RunGuarantee(in);
    return r.holds ? kExitOk : kExitNegative;
  }
  report::OutputDir& dir = *taken;
  const app::GuaranteeResult r = app::RunGuarantee(in);
  dir.Stage("guarantee.json", app::GuaranteeJson(r));
  const app::GuaranteeMember& worst = r.members[static_cast<std::size_t>(r.worst)];
  const problem::Problem worst_problem = app::GuaranteeMemberProblem(in.problem, worst);
  dir.Stage("worst.yaml", "# The member of smallest margin of quadtune guarantee " QUADTUNE_VERSION
                          " on " + in.problem.source_file + "; replay: quadtune simulate worst.yaml\n" +
                              problem::SaveProblemString(worst_problem));
  for (std::size_t i = 0; i < r.violating.size() && i < kMaxViolationFiles; ++i) {
    const auto& m = r.members[static_cast<std::size_t>(r.violating[i])];
    dir.Stage("violation_member_" + std::to_string(m.index) + ".yaml",
              problem::SaveProblemString(app::GuaranteeMemberProblem(in.problem, m)));
  }
  std::vector<report::ScenarioMetrics> runs;
  for (const auto& t : app::RunWithTraces(worst_problem)) {
    dir.Stage(t.trace_file, t.trace_csv);
    runs.push_back(t.metrics);
  }
  dir.Stage("metrics.json", report::MetricsJson(worst_problem.name, worst_problem.controller.type, runs));
  dir.Stage("problem.yaml", problem::SaveProblemString(worst_problem));
  // The problem as written (the nominal member) with the same gains: the report overlays it.
  dir.Stage("nominal.yaml", problem::SaveProblemString(app::MemberProblem(
                                in.problem, in.problem.uncertainty.NominalMember(), 0, "nominal")));
  dir.Commit();

  char buf[256];
  ctx.out << "quadtune guarantee " << in.problem.name << ": " << r.n << " members, "
          << (cluster::Size() > 1 ? std::to_string(cluster::Size()) + " ranks x " : std::string())
          << r.threads << " threads, " << r.wall_seconds << " s\n  " << r.statement << "\n";
  if (cluster::Size() > 1) {
    std::snprintf(buf, sizeof buf,
                  "  MPI: rank 0's block of members %.6g s, wait for the slowest block %.6g s, "
                  "gather of all outcomes %.6g s (%lld bytes)\n",
                  r.block_seconds, r.wait_seconds, r.gather_seconds, r.gather_bytes);
    ctx.out << buf;
  }
  std::snprintf(buf, sizeof buf, "  smallest margin %.6g at member %lld (%s)\n", worst.margin,
                worst.index, r.requirements[static_cast<std::size_t>(worst.binding)].name.c_str());
  ctx.out << buf;
  for (std::size_t q = 0; q < r.requirements.size(); ++q) {
    long long v = 0;
    for (const auto& m : r.members) v += !(m.margins[q] > 0.0);
    std::snprintf(buf, sizeof buf, "    %-44s violated by %lld of %lld\n",
                  r.requirements[q].name.c_str(), v, r.n);
    ctx.out << buf;
  }
  ctx.out << "  assumptions:\n";
  for (const auto& s : r.assumptions) ctx.out << "    - " << s << "\n";
  ctx.out << "wrote " << dir.File("guarantee.json") << ", " << dir.File("worst.yaml") << "\n";
  WriteReportAfterRun(a.out_dir, a.no_report, ctx);
  return r.holds ? kExitOk : kExitNegative;
}

}  // namespace

void AddGuaranteeCommand(CLI::App& app, Context& ctx) {
  auto args = std::make_shared<GuaranteeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "guarantee",
      "A class guarantee by the scenario approach: draws N i.i.d. members of PROBLEM's\n"
      "uncertainty: class (N the smallest with P[Bin(N, E) <= K] <= B), runs them, and states\n"
      "'with confidence 1 - B at most a share E of the class violates a requirement' if at most\n"
      "K violate, or lists the violations. Writes DIR/guarantee.json, DIR/worst.yaml and one\n"
      "problem file per violation (up to 20). Exit code 0: the statement holds; 1: too many\n"
      "violations; 2: bad input.");
  cmd->add_option("PROBLEM", args->problem_file, "Problem file with an uncertainty: section")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--gains", args->gains_file, "Judge these gains instead of the problem's")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out_dir, "Run directory (default out/NAME/guarantee, NAME the problem's name)");
  cmd->add_option("--threads", args->threads, "Threads (0: all cores); results do not depend on it")
      ->capture_default_str();
  cmd->add_option("--epsilon", args->epsilon, "Violating share E to bound, in (0, 1)");
  cmd->add_option("--beta", args->beta, "Probability B that the statement is wrong, in (0, 1)");
  cmd->add_option("--violations", args->violations, "Violations K the statement allows (default 0)");
  cmd->add_option("--seed", args->seed, "Seed of the draws (default: uncertainty.guarantee.seed)");
  AddNoReportFlag(cmd, &args->no_report);
  AddForceFlag(cmd, &args->force);
  cmd->callback([&ctx, args] {
    ctx.distributed = true;  // the members are split over the ranks of an MPI job
    ctx.action = [&ctx, args] { return RunGuaranteeCommand(*args, ctx); };
  });
}

}  // namespace quadtune::cli
