// quadtune verify PROBLEM [--gains FILE] [--theorem theorem1|quadratic] [--mode strict|paper]
//                         [--evidence trajectory|set-sampled|interval] [--any-start] [--search N]
//                         [--out DIR] [--threads N]
#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "certify/quadratic.h"
#include "certify/verify.h"
#include "cli/commands.h"
#include "cluster/cluster.h"
#include "common/text.h"
#include "problem/problem.h"
#include "report/output_dir.h"

namespace quadtune::cli {

namespace {

struct VerifyArgs {
  std::string problem_file;
  std::string gains_file;
  std::string mode;
  std::string evidence;
  std::string theorem = "theorem1";
  std::string out_dir;  ///< --out; empty: out/NAME/verify (DefaultOutDir)
  long long threads = 1;
  long long search = -1;  ///< -1: the default of QuadraticOptions.
  bool no_report = false;
  bool force = false;  ///< --force: replace an earlier run in --out
  bool any_start = false;
};

/// --theorem quadratic: the quadratic certificate (docs/quadratic-certificate.md).
int RunVerifyQuadratic(const VerifyArgs& a, const problem::Problem& p,
                       const certify::VerifyInput& in, Context& ctx) {
  if (!a.mode.empty() || !a.evidence.empty()) {
    throw InputError("--mode and --evidence are options of Theorem 1; the quadratic certificate "
                     "is always strict and proved on interval evidence");
  }
  certify::QuadraticOptions options;
  options.require_starts = !a.any_start;
  if (a.search != -1) {
    if (a.search < 0 || a.search > 100000) {
      throw InputError("--search: expected 0 .. 100000 candidates, got " + std::to_string(a.search));
    }
    options.search_evaluations = static_cast<int>(a.search);
  }
  report::OutputDir dir(a.out_dir, {.owns = {"certificate_quadratic.json"},
                                    .force = a.force,
                                    .inputs = {a.problem_file, a.gains_file},
                                    .command = "quadtune verify --theorem quadratic"});
  const certify::QuadraticCertificate cert = certify::VerifyQuadratic(in, options);
  dir.Stage("certificate_quadratic.json", certify::QuadraticCertificateJson(cert));
  dir.Stage("problem.yaml", problem::SaveProblemString(p));
  dir.Commit();
  ctx.out << "quadtune verify " << p.name << ": " << certify::QuadraticSummary(cert) << "wrote "
          << dir.File("certificate_quadratic.json") << "\n";
  if (!p.airframe.actuation.ideal()) {
    ctx.err << WrapText("quadtune verify: note: the quadratic certificate is about the paper's plant; "
                        "this problem declares actuation: rotors, which it does not cover "
                        "(docs/actuation.md)",
                        "", "  ");
  }
  if (!cert.violations.empty()) {
    ctx.err << WrapText("quadtune verify: " + std::to_string(cert.violations.size()) +
                            " VIOLATION(S): a run contradicts the proof (see refutation.violations)",
                        "", "  ");
  }
  WriteReportAfterRun(a.out_dir, a.no_report, ctx);
  return cert.verdict == "certified" ? kExitOk : kExitNegative;
}

int RunVerify(VerifyArgs a, Context& ctx) {
  problem::Problem p = LoadProblemWithGains(a.problem_file, a.gains_file);
  if (a.out_dir.empty()) a.out_dir = DefaultOutDir(p.name, "verify");
  if (p.controller.type != "dob_dsc") {
    throw InputError("controller.type: Theorem 1 is about the DOB-DSC law; got '" +
                     p.controller.type + "' (verify needs type dob_dsc)");
  }
  certify::VerifyInput in = problem::VerifyInputOf(p, CheckedThreads(a.threads, false));
  if (a.theorem == "quadratic") return RunVerifyQuadratic(a, p, in, ctx);
  if (a.any_start) throw InputError("--any-start is an option of --theorem quadratic");
  if (a.search != -1) throw InputError("--search is an option of --theorem quadratic");
  if (a.theorem != "theorem1") {
    throw InputError("--theorem: expected theorem1 or quadratic, got '" + a.theorem + "'");
  }
  if (!a.mode.empty()) {
    const auto m = certify::ParseMode(a.mode);
    if (!m) throw InputError("--mode: expected strict or paper, got '" + a.mode + "'");
    in.options.mode = *m;
  }
  if (!a.evidence.empty()) {
    const auto e = certify::ParseEvidence(a.evidence);
    if (!e) {
      throw InputError("--evidence: expected trajectory, set-sampled or interval, got '" + a.evidence + "'");
    }
    in.options.evidence = *e;
  }
  // In an MPI job every rank verifies (the refutation runs and the set-sampled suprema's
  // samples and local maximisations split over the ranks, certify/suprema.cc) and rank 0 alone
  // takes the directory and writes (docs/cluster.md).
  std::optional<report::OutputDir> taken;
  TakeRunDirectory(&taken, a.out_dir,
                   {.owns = {"certificate.json", "lyapunov.csv"},
                    .force = a.force,
                    .inputs = {a.problem_file, a.gains_file},
                    .command = "quadtune verify"});
  const certify::Certificate cert = [&in] {
    const cluster::ReplicatedScope replicated;
    return certify::Verify(in);
  }();
  if (!cluster::IsWriter()) return cert.verdict == "certified" ? kExitOk : kExitNegative;
  report::OutputDir& dir = *taken;
  dir.Stage("certificate.json", certify::CertificateJson(cert));
  dir.Stage("lyapunov.csv", LyapunovCsv(cert));
  dir.Stage("problem.yaml", problem::SaveProblemString(p));
  dir.Commit();
  ctx.out << "quadtune verify " << p.name << ": " << certify::VerdictSummary(cert) << "wrote "
          << dir.File("certificate.json") << "\n";
  // Terminal text only (certificate.json keeps every sentence as it was): no line is wider
  // than 100 columns, each long one continues, indented, on the next.
  if (!p.airframe.actuation.ideal()) {
    ctx.err << WrapText("quadtune verify: note: Theorem 1 is about the paper's plant, which takes (F, tau) "
                        "exactly; this problem declares actuation: rotors (allocation, limits, lag, delay), "
                        "which the certificate does not cover: its runs and its refutation use the ideal "
                        "plant (docs/actuation.md)",
                        "", "  ");
  }
  if (!cert.violations.empty()) {
    ctx.err << WrapText("quadtune verify: " + std::to_string(cert.violations.size()) +
                            " VIOLATION(S): the certificate is refuted or its evidence does not support it "
                            "(see refutation.violations)",
                        "", "  ");
  }
  WriteReportAfterRun(a.out_dir, a.no_report, ctx);
  return cert.verdict == "certified" ? kExitOk : kExitNegative;
}

}  // namespace

void AddVerifyCommand(CLI::App& app, Context& ctx) {
  auto args = std::make_shared<VerifyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "verify",
      "Check Theorem 1 of Ha & Park for the gains of PROBLEM: every condition with its margin,\n"
      "every constant with its evidence, the smallest invariant level mu_2 that certifies and\n"
      "its eps, the ultimate bound on ||p - p_r||, and a refutation check against simulation.\n"
      "Writes DIR/certificate.json. Exit code 0 certified, 1 not certified, 2 bad input.");
  cmd->add_option("PROBLEM", args->problem_file, "Problem file (YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--gains", args->gains_file, "Gains file replacing the problem's gains")
      ->check(CLI::ExistingFile);
  AddNoReportFlag(cmd, &args->no_report);
  AddForceFlag(cmd, &args->force);
  cmd->add_option("--mode", args->mode,
                  "strict (sound conditions, default) or paper (exactly (32)-(33)); overrides "
                  "the problem's certify.mode");
  cmd->add_option("--evidence", args->evidence,
                  "trajectory (sup along the runs), set-sampled (sup over sampled points of "
                  "the region, default: a lower estimate, so at best 'certified on sampled "
                  "evidence') or interval (rigorous enclosures over the region: 'proved'); "
                  "overrides certify.evidence");
  cmd->add_option("--theorem", args->theorem,
                  "theorem1 (Ha & Park's Theorem 1, default) or quadratic (a quadratic Lyapunov "
                  "function of the 23 error states with a rigorous bound on the nonlinear "
                  "remainder: proves practical gains; writes DIR/certificate_quadratic.json)")
      ->capture_default_str();
  cmd->add_flag("--any-start", args->any_start,
               "with --theorem quadratic: prove the largest level around zero error even when a "
               "scenario starts outside it (that start is noted and its run not checked)");
  cmd->add_option("--search", args->search,
                  "with --theorem quadratic: candidates of the search for the Lyapunov function "
                  "(default 1500; 0 keeps Q = I; a shorter search is a prefix of a longer one)");
  cmd->add_option("--out", args->out_dir, "Output directory, created if missing (default out/NAME/verify, NAME the problem's name)");
  cmd->add_option("--threads", args->threads,
                  "OpenMP threads (the certificate is the same for any count)")
      ->capture_default_str();
  cmd->callback([&ctx, args] {
    // Theorem 1 is distributed over the ranks of an MPI job; the quadratic certificate runs on
    // rank 0 alone.
    ctx.distributed = args->theorem != "quadratic";
    ctx.action = [&ctx, args] { return RunVerify(*args, ctx); };
  });
}

}  // namespace quadtune::cli
