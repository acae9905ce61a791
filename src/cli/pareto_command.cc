// quadtune pareto RUN_DIR [--point K [--out FILE] [--force]]
// Lists the Pareto front of a tune run; with --point, writes that point's gains as a gains file
// (default RUN_DIR/gains_pareto_K.yaml), all or nothing.
#include <cstdio>
#include <filesystem>
#include <optional>

#include <CLI/CLI.hpp>

#include "app/pareto.h"
#include "cli/commands.h"
#include "report/output_dir.h"

namespace quadtune::cli {

namespace {

struct ParetoArgs {
  std::string run_dir, out;
  std::optional<long long> point;
  bool force = false;
};

int RunParetoCommand(const ParetoArgs& a, Context& ctx) {
  const std::vector<app::ParetoPoint> front = app::ReadParetoFront(a.run_dir);
  const int cheapest = app::LeastCostPoint(front);
  // tune's answer (gains.yaml) is the least-cost evaluation, which need not lie on this front:
  // the cost may include goals the front does not plot, or a mean over scenarios. Marked by
  // its gains, not assumed.
  int reported = -1;
  const std::filesystem::path gains_file = std::filesystem::path(a.run_dir) / "gains.yaml";
  std::error_code ec;
  if (std::filesystem::is_regular_file(gains_file, ec)) {
    const control::ControllerSpec tuned = problem::LoadGainsFile(gains_file.string());
    for (std::size_t k = 0; k < front.size(); ++k) {
      if (front[k].gains == tuned) reported = static_cast<int>(k);
    }
  }
  if (!a.point) {
    ctx.out << "Pareto front of " << a.run_dir << "/tune.json: " << front.size()
            << " feasible, non-dominated points (steady RMSE, peak |tau|, peak thrust)\n";
    char buf[256];
    std::snprintf(buf, sizeof buf, "  %5s  %14s  %14s  %14s  %12s\n", "point", "rmse_steady[m]", "torque_max[Nm]",
                  "thrust_max[N]", "cost");
    ctx.out << buf;
    for (std::size_t k = 0; k < front.size(); ++k) {
      const app::ParetoPoint& p = front[k];
      std::snprintf(buf, sizeof buf, "  %5zu  %14.6g  %14.6g  %14.6g  %12.6g%s\n", k, p.rmse_steady, p.torque_abs_max,
                    p.thrust_max, p.cost.value_or(std::nan("")),
                    static_cast<int>(k) == reported   ? "  <- tune's gains.yaml"
                    : static_cast<int>(k) == cheapest ? "  <- least cost on the front"
                                                      : "");
      ctx.out << buf;
    }
    if (reported < 0 && !front.empty()) {
      ctx.out << "tune's gains.yaml is not on this front (its cost weighs goals the front does not plot)\n";
    }
    if (!front.empty()) ctx.out << "Export one: quadtune pareto " << a.run_dir << " --point K\n";
    return kExitOk;
  }
  if (front.empty()) throw InputError(a.run_dir + "/tune.json: the Pareto front is empty (no feasible point)");
  if (*a.point >= static_cast<long long>(front.size())) {
    throw InputError("--point " + std::to_string(*a.point) + ": the front of " + a.run_dir + " has " +
                     std::to_string(front.size()) + " points (0 .. " + std::to_string(front.size() - 1) + ")");
  }
  const std::size_t k = static_cast<std::size_t>(*a.point);
  const std::filesystem::path out = a.out.empty()
                                        ? std::filesystem::path(a.run_dir) / ("gains_pareto_" + std::to_string(k) + ".yaml")
                                        : std::filesystem::path(a.out);
  if (out.filename().empty() || out.filename() == "." || out.filename() == "..") {
    throw InputError("--out '" + out.string() + "': expected a file name");
  }
  const std::string parent = out.parent_path().empty() ? "." : out.parent_path().string();
  report::OutputDir dir(parent, {.owns = {out.filename().string()},
                                 .force = a.force,
                                 .inputs = {(std::filesystem::path(a.run_dir) / "tune.json").string()},
                                 .command = "quadtune pareto"});
  char head[1024];
  const app::ParetoPoint& p = front[k];
  std::snprintf(head, sizeof head, "# Pareto point %zu of %s/tune.json: steady RMSE %.6g m, peak |tau| %.6g N m, peak thrust %.6g N\n",
                k, a.run_dir.c_str(), p.rmse_steady, p.torque_abs_max, p.thrust_max);
  dir.Stage(out.filename().string(), head + problem::SaveGainsString(p.gains));
  dir.Commit();
  ctx.out << "wrote " << out.string() << " (point " << k << " of " << front.size() << ")\n";
  return kExitOk;
}

}  // namespace

void AddParetoCommand(CLI::App& app, Context& ctx) {
  auto a = std::make_shared<ParetoArgs>();
  CLI::App* cmd = app.add_subcommand(
      "pareto",
      "List the Pareto front of a tune run (feasible, non-dominated points on steady RMSE, peak\n"
      "|tau| and peak thrust) and export any point's gains as a gains file (--point K). Exit code\n"
      "0, 2 bad input.");
  cmd->add_option("RUN_DIR", a->run_dir, "A tune run directory (holding tune.json)")->required();
  cmd->add_option("--point", a->point, "Index of the point to export (as listed)");
  cmd->add_option("--out", a->out, "Gains file to write (default RUN_DIR/gains_pareto_K.yaml)");
  AddForceFlag(cmd, &a->force);
  cmd->callback([&ctx, a] {
    ctx.action = [&ctx, a] {
      if (a->point && *a->point < 0) throw InputError("--point " + std::to_string(*a->point) + ": expected an index >= 0");
      if (!a->point && !a->out.empty()) throw InputError("--out: needs --point K (the point to export)");
      return RunParetoCommand(*a, ctx);
    };
  });
}

}  // namespace quadtune::cli
