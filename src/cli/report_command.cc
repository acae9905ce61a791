// quadtune report RUN_DIR [--no-simulate]: write RUN_DIR/report.html, report.md (figures in
// RUN_DIR/figures/) and report.json from the files of a simulate, tune or verify run.
#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "report/report.h"

namespace quadtune::cli {

namespace {

struct ReportArgs {
  std::string run_dir;
  bool no_simulate = false;
  std::string gnuplot = "gnuplot";
};

int RunReport(const ReportArgs& a, Context& ctx) {
  report::ReportContext rc;
  // The run's own command line is not this one; the report finds it in an earlier report.json
  // or rebuilds one from problem.yaml.
  rc.gnuplot = a.gnuplot;
  rc.simulate_traces = !a.no_simulate;
  const report::ReportResult r = report::WriteRunReport(a.run_dir, rc);
  ctx.out << "quadtune report " << a.run_dir << "\n  " << r.verdict << "\n";
  for (const auto& n : r.notes) ctx.out << "  note: " << n << "\n";
  ctx.out << "wrote " << r.files[0] << ", " << r.files[1] << " (figures in " << a.run_dir
          << "/figures) and " << r.files[2] << "\n";
  return kExitOk;
}

}  // namespace

void AddReportCommand(CLI::App& app, Context& ctx) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "report",
      "Write RUN_DIR/report.html (one self-contained page: verdict, problem, gains, goals,\n"
      "tuning, certificate and the paper's figures), RUN_DIR/report.md with its figures in\n"
      "RUN_DIR/figures/*.svg, and RUN_DIR/report.json, from the files that simulate, tune and\n"
      "verify wrote there. Figures need gnuplot (Debian: gnuplot-nox); without it nothing is\n"
      "written and the exit code is 2.");
  cmd->add_option("RUN_DIR", args->run_dir, "Run directory (the --out of simulate, tune, verify)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_flag("--no-simulate", args->no_simulate,
                "Plot only the run's own traces: simulate nothing (no missing scenario, no initial "
                "gains of a tune, no disturbance-rejection frequency response)");
  cmd->add_option("--gnuplot", args->gnuplot, "gnuplot program (name on PATH or path)")
      ->capture_default_str();
  cmd->callback([&ctx, args] { ctx.action = [&ctx, args] { return RunReport(*args, ctx); }; });
}

}  // namespace quadtune::cli
