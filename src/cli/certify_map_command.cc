// quadtune certify-map PROBLEM [--gains F] [--x GAIN] [--y GAIN] [--grid N]
//                      [--x-range MIN MAX] [--y-range MIN MAX] [--search N] [--out DIR]
//                      [--threads N] [--no-report]
// Parses, calls app::RunCertifyMap, writes the run directory, prints, sets the exit code.
#include <cstdio>

#include <CLI/CLI.hpp>

#include "app/certify_map.h"
#include "cli/commands.h"
#include "report/output_dir.h"

namespace quadtune::cli {

namespace {

struct CertifyMapArgs {
  std::string problem_file, gains_file, out_dir;  ///< --out; empty: out/NAME/certify-map (DefaultOutDir)
  std::string x = "Gamma1", y = "Gamma2";
  std::vector<double> x_range, y_range;
  long long grid = 4, threads = 0, search = 300;
  bool no_report = false;
  bool force = false;  ///< --force: replace an earlier run in --out
};

int RunCertifyMapCommand(CertifyMapArgs a, Context& ctx) {
  app::CertifyMapInput in;
  in.problem = LoadProblemWithGains(a.problem_file, a.gains_file);
  if (a.out_dir.empty()) a.out_dir = DefaultOutDir(in.problem.name, "certify-map");
  in.x_gain = a.x;
  in.y_gain = a.y;
  if (!a.x_range.empty()) {
    in.x_min = a.x_range[0];
    in.x_max = a.x_range[1];
  }
  if (!a.y_range.empty()) {
    in.y_min = a.y_range[0];
    in.y_max = a.y_range[1];
  }
  in.grid = static_cast<int>(a.grid);
  in.threads = CheckedThreads(a.threads);
  if (a.search < 0 || a.search > 100000) throw InputError("--search: expected 0 .. 100000");
  in.quadratic.search_evaluations = static_cast<int>(a.search);
  report::OutputDir dir(a.out_dir, {.owns = {"certify_map.json"},
                                    .force = a.force,
                                    .inputs = {a.problem_file, a.gains_file},
                                    .command = "quadtune certify-map"});
  const app::CertifyMapResult r = app::RunCertifyMap(in);
  dir.Stage("certify_map.json", app::CertifyMapJson(r));
  dir.Stage("problem.yaml", problem::SaveProblemString(in.problem));
  dir.Commit();
  int t1 = 0, quad = 0;
  for (const app::CertifyMapPoint& p : r.points) {
    if (p.problem_point) continue;
    t1 += p.theorem1 == "certified" && p.strength1 == "proved" ? 1 : 0;
    quad += p.quadratic == "certified" ? 1 : 0;
  }
  const app::CertifyMapPoint& own = r.points.back();
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "quadtune certify-map %s: %zu points over %s x %s: Theorem 1 proves %d, the "
                "quadratic certificate proves %d; the problem's gains (%g, %g): Theorem 1 %s (%s), "
                "quadratic %s\n",
                r.problem_name.c_str(), r.points.size() - 1, r.x_gain.c_str(), r.y_gain.c_str(),
                t1, quad, own.x, own.y, own.theorem1.c_str(), own.strength1.c_str(),
                own.quadratic.c_str());
  ctx.out << buf << "wrote " << dir.File("certify_map.json") << "\n";
  WriteReportAfterRun(a.out_dir, a.no_report, ctx);
  return kExitOk;
}

}  // namespace

void AddCertifyMapCommand(CLI::App& app, Context& ctx) {
  auto args = std::make_shared<CertifyMapArgs>();
  CLI::App* cmd = app.add_subcommand(
      "certify-map",
      "Where each theorem proves the gains: a log grid over two gain blocks (every entry of a\n"
      "block set to the grid value), each point verified by Theorem 1 (the problem's certify\n"
      "options) and by the quadratic certificate, with the problem's own gains marked.\n"
      "Writes DIR/certify_map.json and a report with the map. Exit code 0, 2 bad input.");
  cmd->add_option("PROBLEM", args->problem_file, "Problem file (YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--gains", args->gains_file, "Gains file replacing the problem's gains")
      ->check(CLI::ExistingFile);
  cmd->add_option("--x", args->x, "Gain block on the x axis")->capture_default_str();
  cmd->add_option("--y", args->y, "Gain block on the y axis")->capture_default_str();
  cmd->add_option("--x-range", args->x_range, "MIN MAX of the x axis (default: value/10 .. value*10)")
      ->expected(2);
  cmd->add_option("--y-range", args->y_range, "MIN MAX of the y axis (default: value/10 .. value*10)")
      ->expected(2);
  cmd->add_option("--grid", args->grid, "Points per axis (2 .. 12)")->capture_default_str();
  cmd->add_option("--search", args->search,
                  "Candidates of the quadratic certificate's search for N per point (verify "
                  "--theorem quadratic uses 1500; fewer is faster and may prove less)")
      ->capture_default_str();
  cmd->add_option("--out", args->out_dir, "Output directory, created if missing (default out/NAME/certify-map, NAME the problem's name)");
  cmd->add_option("--threads", args->threads,
                  "Threads over the grid points (0: all cores; the map is the same for any count)")
      ->capture_default_str();
  AddNoReportFlag(cmd, &args->no_report);
  AddForceFlag(cmd, &args->force);
  cmd->callback([&ctx, args] { ctx.action = [&ctx, args] { return RunCertifyMapCommand(*args, ctx); }; });
}

}  // namespace quadtune::cli
