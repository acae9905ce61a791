// quadtune simulate PROBLEM [--gains FILE] [--out DIR] [--scenario NAME]
#include <cstdio>
#include <sstream>

#include <CLI/CLI.hpp>

#include "app/work.h"
#include "cli/commands.h"
#include "control/controller_spec.h"
#include "cost/run.h"
#include "report/metrics_json.h"
#include "report/output_dir.h"
#include "sim/trace.h"

namespace quadtune::cli {

namespace {

struct SimulateArgs {
  std::string problem_file;
  std::string gains_file;
  std::string out_dir;  ///< --out; empty: out/NAME/simulate (DefaultOutDir)
  std::string scenario;
  bool no_report = false;
  bool force = false;  ///< --force: replace an earlier run in --out
};

std::string Summary(const report::ScenarioMetrics& r, const std::string& trace_file) {
  const cost::Metrics& m = r.metrics;
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "scenario %s: %s (%s)\n"
                "  steady RMSE ||p - p_r|| %.6g m (x %.3g, y %.3g, z %.3g), max %.4g m\n"
                "  thrust %.4g .. %.4g N, peak |tau| [%.3g, %.3g, %.3g] N m, tilt max %.3g deg\n"
                "  rotor commands out of range or F <= 0: %.1f%% of samples; attitude %s at %.3g s\n"
                "  trace: %s\n",
                r.scenario.c_str(), m.status.c_str(), m.message.c_str(), m.rmse_steady,
                m.rmse_steady_axis[0], m.rmse_steady_axis[1], m.rmse_steady_axis[2],
                m.err_max_steady, m.thrust_min, m.thrust_max, m.torque_abs_max[0],
                m.torque_abs_max[1], m.torque_abs_max[2], m.tilt_max_deg,
                100.0 * m.saturation_fraction, m.attitude_settled ? "settled" : "not settled",
                m.settling_time_attitude, trace_file.c_str());
  return buf;
}

int RunSimulate(SimulateArgs a, Context& ctx) {
  problem::Problem p = LoadProblemWithGains(a.problem_file, a.gains_file);
  if (a.out_dir.empty()) a.out_dir = DefaultOutDir(p.name, "simulate");
  std::vector<const scenario::Scenario*> chosen;
  for (const auto& s : p.scenarios) {
    if (a.scenario.empty() || s.name == a.scenario) chosen.push_back(&s);
  }
  if (chosen.empty()) {
    std::string names;
    for (const auto& s : p.scenarios) names += (names.empty() ? "" : ", ") + s.name;
    throw InputError("--scenario: no scenario named '" + a.scenario + "' in " + a.problem_file +
                     "; valid choices are: " + names);
  }
  app::RefuseAbsurdWork(app::EstimateWork(p, 1.0, "1 run", static_cast<int>(chosen.size())),
                        "quadtune simulate");
  const std::unique_ptr<control::Controller> controller =
      control::MakeController(p.controller, p.airframe);
  const std::int64_t decimation =
      std::llround(p.output.trace_period / p.simulation.sample_period);
  std::vector<std::string> owns = {"metrics.json", "trace.csv"};
  for (std::size_t i = 1; i < chosen.size(); ++i) owns.push_back("trace_" + chosen[i]->name + ".csv");
  report::OutputDir dir(a.out_dir, {.owns = owns,
                                    .force = a.force,
                                    .inputs = {a.problem_file, a.gains_file},
                                    .command = "quadtune simulate"});
  std::vector<report::ScenarioMetrics> runs;
  std::string summary;
  for (std::size_t i = 0; i < chosen.size(); ++i) {
    const scenario::Scenario& s = *chosen[i];
    cost::RunOutput run =
        cost::RunScenario(p.airframe, *controller, s, p.simulation, p.metrics, decimation);
    const std::string trace_name = i == 0 ? "trace.csv" : "trace_" + s.name + ".csv";
    std::ostringstream csv;
    const model::Airframe plant = scenario::PlantAirframe(p.airframe, s);
    sim::WriteTraceCsv(run.trace, plant, csv);
    dir.Stage(trace_name, csv.str());
    runs.push_back({s.name, run.metrics, run.sim.rhs_evaluations, run.sim.steps});
    summary += Summary(runs.back(), dir.File(trace_name));
  }
  dir.Stage("metrics.json", report::MetricsJson(p.name, p.controller.type, runs));
  dir.Stage("problem.yaml", problem::SaveProblemString(p));
  dir.Commit();
  ctx.out << "quadtune simulate " << p.name << " (" << p.controller.type << ", "
          << sim::ToString(p.simulation.loop) << " loop, " << sim::ToString(p.simulation.integrator)
          << ")\n"
          << summary << "wrote " << dir.File("metrics.json") << " and "
          << dir.File("problem.yaml") << "\n";
  WriteReportAfterRun(a.out_dir, a.no_report, ctx);
  // A scenario that stopped early (lost vehicle, non-finite state, step budget) is a negative
  // answer: the files say how far it got, and the exit code says that it did not finish.
  std::vector<std::string> stopped;
  for (const auto& r : runs) {
    if (r.metrics.status != "ok") stopped.push_back(r.scenario + " (" + r.metrics.status + ")");
  }
  if (!stopped.empty()) {
    std::string list;
    for (const auto& s : stopped) list += (list.empty() ? "" : ", ") + s;
    ctx.err << "quadtune simulate: " << stopped.size() << " scenario(s) stopped early: " << list
            << " (exit code 1)\n";
    return kExitNegative;
  }
  return kExitOk;
}

}  // namespace

void AddSimulateCommand(CLI::App& app, Context& ctx) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Simulate the closed loop of every scenario of PROBLEM and write DIR/metrics.json,\n"
      "DIR/trace.csv (first scenario; trace_<name>.csv for the others) and DIR/problem.yaml\n"
      "(the resolved problem). Metrics are defined in README.md, section Metrics.\n"
      "Exit code 0: every scenario ran to the end; 1: one stopped early (files still written);\n"
      "2: bad input.");
  cmd->add_option("PROBLEM", args->problem_file, "Problem file (YAML), e.g. problems/ha_park_2022.yaml")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--gains", args->gains_file,
                  "Gains file (controller: {type, gains}) replacing the problem's gains, e.g. the "
                  "gains.yaml that 'quadtune tune' writes")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out_dir, "Output directory, created if missing (default out/NAME/simulate, NAME the problem's name)");
  cmd->add_option("--scenario", args->scenario, "Simulate only the scenario with this name");
  AddNoReportFlag(cmd, &args->no_report);
  AddForceFlag(cmd, &args->force);
  cmd->callback([&ctx, args] { ctx.action = [&ctx, args] { return RunSimulate(*args, ctx); }; });
}

}  // namespace quadtune::cli
