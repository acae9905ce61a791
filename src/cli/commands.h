// Internal to cli/: each subcommand registers itself on the app and sets `action`, run after
// parsing. Actions return an exit code and throw InputError for bad input.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <ostream>
#include <string>

#include "certify/certificate.h"
#include "cli/cli.h"
#include "problem/problem.h"
#include "report/output_dir.h"

namespace CLI {
class App;
}

namespace quadtune::cli {

struct Context {
  std::ostream& out;
  std::ostream& err;
  std::function<int()> action;
  std::string command_line;  ///< The exact command, for reports.
  /// Set by a command whose work is split over the ranks of an MPI job (cluster.h): every rank
  /// runs its action. Any other command runs on rank 0 alone.
  bool distributed = false;
};

void AddSimulateCommand(CLI::App& app, Context& ctx);
void AddCheckCommand(CLI::App& app, Context& ctx);
void AddTuneCommand(CLI::App& app, Context& ctx);
void AddReproduceCommand(CLI::App& app, Context& ctx);
void AddVerifyCommand(CLI::App&, Context&);
void AddCheckCertificateCommand(CLI::App&, Context&);
void AddReportCommand(CLI::App& app, Context& ctx);
void AddStressCommand(CLI::App& app, Context& ctx);
void AddGuaranteeCommand(CLI::App& app, Context& ctx);
void AddEvaluateCommand(CLI::App& app, Context& ctx);
void AddCertifyMapCommand(CLI::App& app, Context& ctx);
void AddInitCommand(CLI::App& app, Context& ctx);
void AddParetoCommand(CLI::App& app, Context& ctx);

/// lyapunov.csv: V_T(t) and ||p - p_r||(t) of the certificate's refutation runs (for the
/// report's V_T figure), at most 2000 rows per run, each the largest values of its stretch.
std::string LyapunovCsv(const certify::Certificate& cert);

/// Takes the run directory into `*dir` on rank 0 (all of OutputDir's checks, before the work)
/// and tells the other ranks of an MPI job whether it could (cluster::AllAgree), so that a
/// refusal ends every rank at once. Rank 0 rethrows its refusal; the others, which leave
/// `*dir` empty, throw an InputError that says rank 0 refused (its stderr is silent there).
void TakeRunDirectory(std::optional<report::OutputDir>* dir, const std::string& path,
                      report::OutputPolicy policy);

/// Adds `--no-report` to a command that writes a run directory.
void AddNoReportFlag(CLI::App* cmd, bool* no_report);
/// --force: replace the files of an earlier run in --out (report::OutputPolicy::force).
void AddForceFlag(CLI::App* cmd, bool* force);

/// After a command committed its results to `run_dir`: writes the run report (report.html,
/// report.md with figures/, report.json) unless `no_report`, and says where it is. A report that
/// cannot be written (gnuplot missing, say) does not undo the results: the reason goes to
/// ctx.err with the command that writes the report later, and the function returns false.
bool WriteReportAfterRun(const std::string& run_dir, bool no_report, Context& ctx);

/// More threads than this are refused: OpenMP cannot start hundreds of thousands of threads, and
/// on any machine quadtune targets nothing is gained beyond the core count.
inline constexpr long long kMaxThreads = 256;
/// `--threads` checked: 0 (all cores, only when `zero_means_all`) to kMaxThreads; InputError
/// naming the option and the range otherwise.
int CheckedThreads(long long threads, bool zero_means_all = true);
/// `--seed` read at full width: an integer in [0, 2^64 - 1], nothing else (no sign, no
/// fraction, no wrap-around); empty text means "the problem's seed" (nullopt).
std::optional<std::uint64_t> ParseSeed(const std::string& text);

/// The default run directory of a command: out/NAME/COMMAND, so that runs of different problems
/// and commands never share one.
std::string DefaultOutDir(const std::string& problem_name, const std::string& command);

/// Loads the problem and, if `gains_file` is not empty, replaces its controller by the file's.
problem::Problem LoadProblemWithGains(const std::string& problem_file,
                                      const std::string& gains_file);

}  // namespace quadtune::cli
