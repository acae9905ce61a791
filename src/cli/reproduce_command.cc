// quadtune reproduce [--out DIR] [--threads N] [--budget N] [--quiet]: Section 4 of
// [HaPark2022] run, compared claim by claim with the paper, each difference with its evidence.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "control/observer_response.h"
#include "cost/run.h"
#include "report/metrics_json.h"
#include "report/output_dir.h"
#include "sim/trace.h"
#include "tune/problem_objective.h"
#include "tune/tuner.h"

namespace quadtune::cli {

namespace {

using nlohmann::ordered_json;

struct ReproduceArgs {
  std::string dob_problem = "problems/ha_park_2022.yaml";
  std::string rbsmc_problem = "problems/ha_park_2022_rbsmc.yaml";
  std::string out_dir = "out/reproduce";
  long long threads = 0;
  int budget = 600;
  bool quiet = false;
  bool no_report = false;
  bool force = false;  ///< --force: replace an earlier run in --out
};

std::string F(const char* fmt, double v) {
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

ordered_json Num(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }
ordered_json Vec(const Eigen::Vector3d& v) { return {Num(v[0]), Num(v[1]), Num(v[2])}; }

struct Run {
  std::string label;
  cost::RunOutput out;
};

Run Simulate(const std::string& label, const problem::Problem& p, const scenario::Scenario& s,
             const control::ControllerSpec& spec, const sim::SimulationOptions& sim,
             const cost::MetricsOptions& metrics, bool trace) {
  const auto controller = control::MakeController(spec, p.airframe);
  const std::int64_t decimation =
      trace ? std::llround(p.output.trace_period / sim.sample_period) : 0;
  return {label, cost::RunScenario(p.airframe, *controller, s, sim, metrics, decimation)};
}

void StageRun(report::OutputDir& dir, const std::string& prefix, const problem::Problem& p,
              const control::ControllerSpec& spec, const std::vector<Run>& runs) {
  std::vector<report::ScenarioMetrics> metrics;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    std::ostringstream csv;
    sim::WriteTraceCsv(runs[i].out.trace, p.airframe, csv);
    dir.Stage(prefix + (i == 0 ? "_trace.csv" : "_trace_" + runs[i].label + ".csv"), csv.str());
    metrics.push_back({runs[i].label, runs[i].out.metrics, runs[i].out.sim.rhs_evaluations,
                       runs[i].out.sim.steps});
  }
  dir.Stage(prefix + "_metrics.json", report::MetricsJson(p.name, spec.type, metrics));
  problem::Problem q = p;
  q.controller = spec;
  dir.Stage(prefix + "_problem.yaml", problem::SaveProblemString(q));
}

const scenario::Scenario& Find(const problem::Problem& p, const std::string& name) {
  for (const auto& s : p.scenarios)
    if (s.name == name) return s;
  throw InputError(p.source_file + ": scenarios: expected a scenario named '" + name + "'");
}

int RunReproduce(const ReproduceArgs& a, Context& ctx) {
  (void)CheckedThreads(a.threads);  // refused before any work
  const auto t0 = std::chrono::steady_clock::now();
  const problem::Problem dob = problem::LoadProblemFile(a.dob_problem);
  const problem::Problem rb = problem::LoadProblemFile(a.rbsmc_problem);
  if (dob.controller.type != "dob_dsc") throw InputError(a.dob_problem + ": controller.type: expected dob_dsc");
  if (rb.controller.type != "rb_smc") throw InputError(a.rbsmc_problem + ": controller.type: expected rb_smc");
  if (!rb.tuning.present) {
    throw InputError(a.rbsmc_problem + ": tuning: missing section (the RB-SMC gains to tune)");
  }
  if (a.budget < 20) throw InputError("--budget: expected at least 20 evaluations");
  // The directory is taken before the work: its lock, the refusal of an earlier run and of an
  // input inside it come first.
  report::OutputDir dir(a.out_dir,
                        {.owns = {"reproduce.json", "reproduce.md", "rb_smc_gains.yaml",
                                  "dob_dsc_metrics.json", "rb_smc_metrics.json",
                                  "dob_dsc_problem.yaml", "rb_smc_problem.yaml",
                                  "dob_dsc_trace.csv", "rb_smc_trace.csv"},
                         .owns_patterns = {"dob_dsc_trace_*.csv", "rb_smc_trace_*.csv"},
                         .force = a.force,
                         .inputs = {a.dob_problem, a.rbsmc_problem},
                         .command = "quadtune reproduce"});
  const scenario::Scenario& nominal = Find(dob, "nominal");
  const scenario::Scenario& noisy = Find(dob, "noise");
  auto say = [&](const std::string& s) {
    if (!a.quiet) ctx.err << s << "\n";
  };

  // 1. DOB-DSC with the paper's gains, without and with noise.
  say("reproduce: DOB-DSC, paper gains");
  std::vector<Run> dob_runs = {
      Simulate("nominal", dob, nominal, dob.controller, dob.simulation, dob.metrics, true),
      Simulate("noise", dob, noisy, dob.controller, dob.simulation, dob.metrics, true)};
  const cost::Metrics& md = dob_runs[0].out.metrics;
  const cost::Metrics& mdn = dob_runs[1].out.metrics;
  if (md.status != "ok") throw InputError("reproduce: the DOB-DSC run failed: " + md.message);

  // 2. RB-SMC tuned, as the paper did by trial and error, to the same steady RMSE: the
  //    gentlest RB-SMC (peak torque, thrust overshoot) whose RMSE is at most DOB-DSC's.
  say("reproduce: tuning RB-SMC to DOB-DSC's steady RMSE (" + F("%.6g", md.rmse_steady) + " m)");
  problem::Problem rbt = rb;
  rbt.scenarios = {Find(rb, "nominal")};
  cost::ObjectiveOptions goals;
  goals.goals = {{"rmse_steady", md.rmse_steady, 1.0, true},
                 {"torque_abs_max", md.torque_abs_max.maxCoeff(), 1.0, false},
                 {"input_overshoot_thrust", md.input_overshoot_thrust, 1.0, false}};
  const cost::ObjectiveProblem objective{rbt.airframe, rbt.scenarios, rbt.simulation, rbt.metrics,
                                         goals};
  const tune::SearchSpace space(rb.tuning.parameters);
  tune::TunerOptions options = rb.tuning.tuner;
  options.threads = CheckedThreads(a.threads);
  long long total = 0;
  for (const auto& s : options.stages) total += s.evaluations;
  for (auto& s : options.stages) {
    s.evaluations = std::max(1, static_cast<int>(s.evaluations * static_cast<double>(a.budget) /
                                                 static_cast<double>(total)));
  }
  const tune::ObjectiveFn fn = tune::MakeProblemObjective(objective, rb.controller, space);
  const tune::TuneSummary tuned =
      tune::Tune(fn, space, space.Extract(rb.controller), options, nullptr, nullptr, nullptr);
  control::ControllerSpec rb_spec = rb.controller;
  space.Apply(tuned.best_x, &rb_spec);
  std::vector<Run> rb_runs = {
      Simulate("nominal", rb, Find(rb, "nominal"), rb_spec, rb.simulation, rb.metrics, true),
      Simulate("noise", rb, Find(rb, "noise"), rb_spec, rb.simulation, rb.metrics, true)};
  const cost::Metrics& mr = rb_runs[0].out.metrics;
  const cost::Metrics& mrn = rb_runs[1].out.metrics;
  const Run rb_start =
      Simulate("nominal", rb, Find(rb, "nominal"), rb.controller, rb.simulation, rb.metrics, false);

  // 3. Sensitivity of DOB-DSC's numbers to the unstated choices and to the disturbances.
  say("reproduce: sensitivity runs");
  struct Variant {
    std::string name;
    scenario::Scenario s;
    sim::SimulationOptions sim;
    cost::MetricsOptions metrics;
  };
  std::vector<Variant> variants;
  auto add = [&](const std::string& name) -> Variant& {
    variants.push_back({name, nominal, dob.simulation, dob.metrics});
    return variants.back();
  };
  add("as the paper (RK4, 1 ms, window [20, 60] s)");
  add("no torque disturbance").s.tau_d = {};
  add("no force disturbance").s.d = {};
  {
    Variant& v = add("no disturbance at all");
    v.s.d = {};
    v.s.tau_d = {};
  }
  add("window [40, 60] s").metrics.t_ss = 40.0;
  add("window [10, 60] s").metrics.t_ss = 10.0;
  add("psi(0) = pi/4 (aligned with psi_r)").s.initial.q[2] = std::numbers::pi / 4;
  add("phi(0) = theta(0) = 5 deg").s.initial.q.head<2>().setConstant(5.0 * std::numbers::pi / 180);
  {
    Variant& v = add("Dormand-Prince, rtol 1e-9");
    v.sim.integrator = sim::IntegratorType::kDopri5;
    v.sim.rtol = 1e-9;
    v.sim.atol = 1e-11;
  }
  {
    Variant& v = add("sampled loop, 1 kHz zero-order hold");
    v.sim.loop = sim::LoopType::kSampled;
    v.sim.control_period = 1e-3;
  }
  {
    Variant& v = add("sampled loop, 250 Hz zero-order hold");
    v.sim.loop = sim::LoopType::kSampled;
    v.sim.control_period = 4e-3;
    v.sim.sample_period = 4e-3;
  }
  ordered_json sensitivity = ordered_json::array();
  for (const Variant& v : variants) {
    const Run r = Simulate(v.name, dob, v.s, dob.controller, v.sim, v.metrics, false);
    const cost::Metrics& m = r.out.metrics;
    sensitivity.push_back({{"variant", v.name},
                           {"status", m.status},
                           {"rmse_steady", Num(m.rmse_steady)},
                           {"dtilde_max_steady", Vec(m.dtilde_max_steady)},
                           {"tautilde_max_steady", Vec(m.tautilde_max_steady)}});
  }

  // 4. The torque observer's residual, analytically.
  const double pi = std::numbers::pi;
  const double w[3] = {8 * pi, pi, 4 * pi};
  ordered_json observer = ordered_json::array();
  for (int i = 0; i < 3; ++i) {
    const double amplitude = 1.0 / (std::sqrt(3.0) * dob.airframe.J[i]);
    const double gain = control::TorqueObserverResidualGain(dob.controller.dob_dsc.K3[i],
                                                            dob.controller.dob_dsc.L2[i], w[i]);
    observer.push_back({{"axis", i},
                        {"omega", w[i]},
                        {"amplitude", amplitude},
                        {"gain", gain},
                        {"predicted_tautilde", gain * amplitude},
                        {"simulated_tautilde", md.tautilde_max_steady[i]}});
  }

  // 5. The paper's claims, each with ours and a verdict.
  ordered_json claims = ordered_json::array();
  auto claim = [&](const std::string& what, const std::string& paper, const std::string& ours,
                   const std::string& verdict, const std::string& cause) {
    claims.push_back({{"claim", what}, {"paper", paper}, {"quadtune", ours}, {"verdict", verdict},
                      {"cause", cause}});
  };
  claim("steady-state RMSE of ||p - p_r||, DOB-DSC", "0.003 m", F("%.4g m", md.rmse_steady),
        md.rmse_steady < 0.0035 ? "reproduced" : "differs",
        "the torque observer's residual drives the error: without tau_d the RMSE is " +
            F("%.3g m", sensitivity[1]["rmse_steady"].get<double>()) +
            "; the window and the initial attitude do not change it (sensitivity table)");
  claim("steady-state RMSE, RB-SMC", "0.024 m", F("%.4g m (tuned to DOB-DSC's)", mr.rmse_steady),
        "not comparable",
        "the paper gives no RB-SMC gains; quadtune tunes RB-SMC to DOB-DSC's RMSE as the paper "
        "says it did (hand-picked starting gains give " +
            F("%.3g m", rb_start.out.metrics.rmse_steady) + ")");
  claim("d_tilde converges to 0.001", "0.001 m/s^2",
        F("%.2g m/s^2 (max over axes in the window)", md.dtilde_max_steady.maxCoeff()),
        md.dtilde_max_steady.maxCoeff() <= 0.0015 ? "reproduced" : "differs",
        "dhat' = L1 dtilde + Phi(psi) e1 (17): dtilde settles at the size of e1 / L1, and e1 is "
        "kept non-zero by the torque residual; without tau_d it is " +
            F("%.2g m/s^2", sensitivity[1]["dtilde_max_steady"][0].get<double>()));
  claim("tau_tilde converges to 0.05", "0.05 rad/s^2",
        F("[%.3g, ", md.tautilde_max_steady[0]) + F("%.3g, ", md.tautilde_max_steady[1]) +
            F("%.3g] rad/s^2", md.tautilde_max_steady[2]),
        md.tautilde_max_steady.maxCoeff() <= 0.075 ? "reproduced" : "refuted",
        "tautilde/tau_d = s(s+K3)/(s^2+(K3+L2)s+K3L2+1) has gains " +
            F("%.3f, ", observer[0]["gain"].get<double>()) +
            F("%.3f, ", observer[1]["gain"].get<double>()) +
            F("%.3f", observer[2]["gain"].get<double>()) +
            " at 8pi, pi, 4pi rad/s: no simulation of these gains can reach 0.05");
  const bool faster = mr.settling_time_attitude * 2.0 < md.settling_time_attitude;
  claim("RB-SMC's attitude errors settle more than twice as fast", "yes (Figures 2d, 3d)",
        F("DOB-DSC %.3g s, ", md.settling_time_attitude) +
            F("RB-SMC %.3g s", mr.settling_time_attitude) + F(" (band %.3g rad)", dob.metrics.settling_band),
        faster ? "reproduced" : "not reproduced",
        "settling time of ||q - q_d|| into the band, both controllers on the same scenario");
  const bool gentler = md.torque_abs_max.maxCoeff() < mr.torque_abs_max.maxCoeff() &&
                       md.input_overshoot_thrust < mr.input_overshoot_thrust;
  claim("same tracking with lower gains and smaller input overshoot (Figure 4)", "yes",
        F("peak |tau| DOB-DSC %.3g N m, ", md.torque_abs_max.maxCoeff()) +
            F("RB-SMC %.3g N m; ", mr.torque_abs_max.maxCoeff()) +
            F("thrust overshoot %.3g vs ", md.input_overshoot_thrust) +
            F("%.3g", mr.input_overshoot_thrust),
        gentler ? "confirmed" : "refuted",
        "RB-SMC tuned by quadtune to at most DOB-DSC's steady RMSE while minimising its peak "
        "torque and thrust overshoot: the fairest RB-SMC for this comparison");
  claim("good tracking under measurement noise (variance 0.001 on q, q')", "yes (Figure 6)",
        F("DOB-DSC RMSE %.4g m with noise, ", mdn.rmse_steady) +
            F("%.4g m without; ", md.rmse_steady) +
            F("peak |tau| %.3g N m (RB-SMC with noise: ", mdn.torque_abs_max.maxCoeff()) +
            F("RMSE %.4g m, ", mrn.rmse_steady) + F("peak |tau| %.3g N m)", mrn.torque_abs_max.maxCoeff()),
        mdn.rmse_steady < 1.5 * md.rmse_steady ? "confirmed" : "refuted",
        "tracking is robust; the torque command is not: noise on q' passes through K3, L2 and "
        "1/Gamma2 into tau");

  // 6. At equal tracking: the comparison the paper's argument rests on.
  ordered_json comparison = ordered_json::array();
  for (const auto* r : {&dob_runs[0], &rb_runs[0], &dob_runs[1], &rb_runs[1]}) {
    const bool is_dob = r == &dob_runs[0] || r == &dob_runs[1];
    const cost::Metrics& m = r->out.metrics;
    comparison.push_back({{"controller", is_dob ? "dob_dsc" : "rb_smc"},
                          {"scenario", r->label},
                          {"status", m.status},
                          {"rmse_steady", Num(m.rmse_steady)},
                          {"settling_time_attitude", Num(m.settling_time_attitude)},
                          {"thrust_max", Num(m.thrust_max)},
                          {"thrust_rms", Num(m.thrust_rms)},
                          {"torque_abs_max", Vec(m.torque_abs_max)},
                          {"torque_rms", Vec(m.torque_rms)},
                          {"input_overshoot_thrust", Num(m.input_overshoot_thrust)},
                          {"saturation_fraction", Num(m.saturation_fraction)}});
  }

  ordered_json j;
  j["paper"] = "Ha & Park, Disturbance Observer-Based Control for Trajectory Tracking of a Quadrotor";
  j["version"] = QUADTUNE_VERSION;
  j["claims"] = claims;
  j["comparison_at_equal_tracking"] = comparison;
  j["observer_frequency_response"] = observer;
  j["sensitivity"] = sensitivity;
  ordered_json rbj;
  rbj["evaluations"] = tuned.evaluations;
  rbj["feasible"] = tuned.feasible;
  rbj["best_cost"] = Num(tuned.best_cost);
  rbj["seed"] = options.seed;
  rbj["stages"] = ordered_json::array();
  for (const auto& s : tuned.stages) {
    rbj["stages"].push_back({{"algorithm", s.algorithm}, {"evaluations", s.evaluations},
                             {"termination", s.termination}, {"best_cost", Num(s.best_cost)}});
  }
  j["rb_smc_tuning"] = rbj;

  // Markdown summary.
  std::ostringstream md_out;
  md_out << "# Section 4 of Ha & Park, reproduced by quadtune " << QUADTUNE_VERSION << "\n\n"
         << "Command: `" << ctx.command_line << "`. DOB-DSC: `" << a.dob_problem
         << "` (the paper's gains). RB-SMC: `" << a.rbsmc_problem
         << "` (a reconstruction of [36]'s structure, see `src/control/rb_smc_controller.h`), tuned by "
            "quadtune to at most DOB-DSC's steady RMSE with the gentlest inputs ("
         << tuned.evaluations << " evaluations, seed " << options.seed << ").\n\n"
         << "## The paper's claims\n\n| claim | paper | quadtune | verdict | cause and evidence |\n|---|---|---|---|---|\n";
  for (const auto& c : claims) {
    md_out << "| " << c["claim"].get<std::string>() << " | " << c["paper"].get<std::string>()
           << " | " << c["quadtune"].get<std::string>() << " | **" << c["verdict"].get<std::string>()
           << "** | " << c["cause"].get<std::string>() << " |\n";
  }
  md_out << "\n## At equal tracking\n\n| controller | scenario | status | steady RMSE [m] | attitude "
            "settling [s] | peak F [N] | RMS F [N] | peak \\|tau\\| [N m] | RMS tau [N m] | "
            "thrust overshoot | not flyable |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : comparison) {
    auto v3 = [](const ordered_json& v) {
      std::string s;
      for (const auto& x : v) s += (s.empty() ? "" : ", ") + (x.is_null() ? std::string("-") : F("%.3g", x.get<double>()));
      return s;
    };
    auto n = [](const ordered_json& x, const char* fmt) {
      return x.is_null() ? std::string("-") : F(fmt, x.get<double>());
    };
    md_out << "| " << c["controller"].get<std::string>() << " | " << c["scenario"].get<std::string>()
           << " | " << c["status"].get<std::string>() << " | " << n(c["rmse_steady"], "%.5f")
           << " | " << n(c["settling_time_attitude"], "%.3g") << " | " << n(c["thrust_max"], "%.4g")
           << " | " << n(c["thrust_rms"], "%.4g") << " | " << v3(c["torque_abs_max"]) << " | "
           << v3(c["torque_rms"]) << " | " << n(c["input_overshoot_thrust"], "%.3g") << " | "
           << n(c["saturation_fraction"], "%.1f") << " |\n";
  }
  md_out << "\n\"not flyable\": share of samples whose (F, tau) needs a negative or above-limit "
            "squared rotor speed with the problem's (assumed) rotor data, or F <= 0.\n\n"
         << "## Why tau_tilde cannot reach 0.05: the observer's frequency response\n\n"
         << "| axis | w [rad/s] | \\|tau_d\\| [rad/s^2] | gain of s(s+K3)/(s^2+(K3+L2)s+K3L2+1) | "
            "predicted max \\|tau_tilde\\| | simulated |\n|---|---|---|---|---|---|\n";
  for (const auto& o : observer) {
    md_out << "| " << "xyz"[o["axis"].get<int>()] << " | " << F("%.4g", o["omega"].get<double>())
           << " | " << F("%.3f", o["amplitude"].get<double>()) << " | "
           << F("%.4f", o["gain"].get<double>()) << " | "
           << F("%.3f", o["predicted_tautilde"].get<double>()) << " | "
           << F("%.3f", o["simulated_tautilde"].get<double>()) << " |\n";
  }
  md_out << "\n## Sensitivity of DOB-DSC's numbers\n\n| variant | status | steady RMSE [m] | max "
            "\\|d_tilde\\| | max \\|tau_tilde\\| |\n|---|---|---|---|---|\n";
  for (const auto& v : sensitivity) {
    auto v3 = [](const ordered_json& x) {
      std::string s;
      for (const auto& e : x) s += (s.empty() ? "" : ", ") + (e.is_null() ? std::string("-") : F("%.3g", e.get<double>()));
      return s;
    };
    md_out << "| " << v["variant"].get<std::string>() << " | " << v["status"].get<std::string>()
           << " | " << (v["rmse_steady"].is_null() ? std::string("-") : F("%.7f", v["rmse_steady"].get<double>()))
           << " | " << v3(v["dtilde_max_steady"]) << " | " << v3(v["tautilde_max_steady"]) << " |\n";
  }
  md_out << "\nFiles: `reproduce.json` (every number above), `dob_dsc_*` and `rb_smc_*` (metrics, "
            "traces of the nominal and noise scenarios, resolved problems), `rb_smc_gains.yaml`.\n";

  StageRun(dir, "dob_dsc", dob, dob.controller, dob_runs);
  StageRun(dir, "rb_smc", rb, rb_spec, rb_runs);
  dir.Stage("rb_smc_gains.yaml", "# RB-SMC tuned by quadtune reproduce to DOB-DSC's steady RMSE\n" +
                                     problem::SaveGainsString(rb_spec));
  dir.Stage("reproduce.json", j.dump(2) + "\n");
  dir.Stage("reproduce.md", md_out.str());
  dir.Commit();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ctx.out << "quadtune reproduce: Section 4 of Ha & Park (" << F("%.1f s", wall) << ")\n";
  for (const auto& c : claims) {
    ctx.out << "  [" << c["verdict"].get<std::string>() << "] " << c["claim"].get<std::string>()
            << ": paper " << c["paper"].get<std::string>() << ", quadtune "
            << c["quadtune"].get<std::string>() << "\n";
  }
  ctx.out << "wrote " << dir.File("reproduce.md") << " and " << dir.File("reproduce.json") << "\n";
  WriteReportAfterRun(a.out_dir, a.no_report, ctx);
  return kExitOk;
}

}  // namespace

void AddReproduceCommand(CLI::App& app, Context& ctx) {
  auto args = std::make_shared<ReproduceArgs>();
  CLI::App* cmd = app.add_subcommand(
      "reproduce",
      "Run Section 4 of Ha & Park: DOB-DSC with the paper's gains (with and without noise),\n"
      "RB-SMC tuned to the same steady RMSE, sensitivity runs and the observer's frequency\n"
      "response; compare every number the paper states and write DIR/reproduce.md and\n"
      "DIR/reproduce.json with the evidence for each verdict.");
  cmd->add_option("--out", args->out_dir, "Output directory")->capture_default_str();
  cmd->add_option("--dob-dsc", args->dob_problem, "The DOB-DSC problem")->capture_default_str()->check(CLI::ExistingFile);
  cmd->add_option("--rb-smc", args->rbsmc_problem, "The RB-SMC problem (with a tuning: section)")
      ->capture_default_str()
      ->check(CLI::ExistingFile);
  cmd->add_option("--threads", args->threads, "Threads (0: all cores)")->capture_default_str();
  cmd->add_option("--budget", args->budget, "Evaluations for tuning RB-SMC")->capture_default_str();
  cmd->add_flag("--quiet", args->quiet, "No progress output");
  AddNoReportFlag(cmd, &args->no_report);
  AddForceFlag(cmd, &args->force);
  cmd->callback([&ctx, args] { ctx.action = [&ctx, args] { return RunReproduce(*args, ctx); }; });
}

}  // namespace quadtune::cli
