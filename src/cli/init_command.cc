// quadtune init --mass M --arm-length L [--name NAME] [--layout L] [--inertia JX JY JZ]
//               [--lift-coefficient B | --thrust-to-weight R] [--rotor-speed-max W]
//               [--drag-coefficient C] [--mission circle|figure8|hover] [--radius R]
//               [--speed V] [--out FILE] [--force]
// Parses, calls app::InitProblem, writes the file (atomically; an existing one only with
// --force), prints what was assumed and what check warns about.
#include <filesystem>

#include <CLI/CLI.hpp>

#include "app/init.h"
#include "cli/commands.h"
#include "report/output_dir.h"

namespace quadtune::cli {

namespace {

struct InitArgs {
  std::string name = "my_quad", layout = "quad_x", mission = "circle", out;
  double mass = 0, arm_length = 0, rotor_speed_max = 1000, gravity = 9.81;
  std::vector<double> inertia;
  std::optional<double> lift, thrust_to_weight, drag, radius, speed;
  bool force = false;
};

int RunInitCommand(const InitArgs& a, Context& ctx) {
  app::InitSpec spec;
  spec.name = a.name;
  spec.mass = a.mass;
  spec.arm_length = a.arm_length;
  if (!model::ParseRotorLayout(a.layout, &spec.layout) || spec.layout == model::RotorLayout::kCustom) {
    throw InputError("--layout '" + a.layout + "': expected one of quad_plus, quad_x, hexa_x, octa_x");
  }
  if (!a.inertia.empty()) spec.inertia = Eigen::Vector3d(a.inertia[0], a.inertia[1], a.inertia[2]);
  spec.lift_coefficient = a.lift;
  spec.thrust_to_weight = a.thrust_to_weight;
  spec.rotor_speed_max = a.rotor_speed_max;
  spec.drag_coefficient = a.drag;
  spec.gravity = a.gravity;
  if (!app::ParseInitMission(a.mission, &spec.mission)) {
    throw InputError("--mission '" + a.mission + "': expected one of circle, figure8, hover");
  }
  spec.radius = a.radius;
  spec.speed = a.speed;
  const app::InitResult r = app::InitProblem(spec);

  const std::filesystem::path out = a.out.empty() ? std::filesystem::path(a.name + ".yaml") : std::filesystem::path(a.out);
  if (out.filename().empty() || out.filename() == "." || out.filename() == "..") {
    throw InputError("--out '" + out.string() + "': expected a file name");
  }
  const std::string parent = out.parent_path().empty() ? "." : out.parent_path().string();
  report::OutputDir dir(parent, {.owns = {out.filename().string()}, .force = a.force, .command = "quadtune init"});
  dir.Stage(out.filename().string(), r.yaml);
  dir.Commit();
  ctx.out << "wrote " << out.string() << "\n";
  if (!r.assumptions.empty()) {
    ctx.out << "Assumed (marked ASSUMED or ESTIMATED in the file; measure these):\n";
    for (const std::string& s : r.assumptions) ctx.out << "  - " << s << "\n";
  }
  if (r.warnings.empty()) {
    ctx.out << "quadtune check finds no pitfall in it.\n";
  } else {
    ctx.out << "quadtune check warns (" << r.warnings.size() << "):\n";
    for (const std::string& s : r.warnings) ctx.out << "  - " << s << "\n";
  }
  ctx.out << "Next: quadtune check " << out.string() << "; quadtune tune " << out.string() << " --out out/"
          << a.name << "/tune\n";
  return kExitOk;
}

}  // namespace

void AddInitCommand(CLI::App& app, Context& ctx) {
  auto a = std::make_shared<InitArgs>();
  CLI::App* cmd = app.add_subcommand(
      "init",
      "Write a first problem file for a new airframe from its mass and arm length (and, if known,\n"
      "inertia, rotor constants or thrust-to-weight): a mission that starts consistently, a noisy\n"
      "copy of it, and a tuning section scaled to the airframe. Every estimated number is listed\n"
      "and marked in the file. Exit code 0, 2 bad input (nothing written).");
  cmd->add_option("--mass", a->mass, "Mass [kg]")->required();
  cmd->add_option("--arm-length", a->arm_length, "Centre-to-rotor distance [m]")->required();
  cmd->add_option("--name", a->name, "Problem name (letters, digits, _ . -)")->capture_default_str();
  cmd->add_option("--layout", a->layout, "Rotor layout: quad_plus, quad_x, hexa_x, octa_x")->capture_default_str();
  cmd->add_option("--inertia", a->inertia, "JXX JYY JZZ [kg m^2] (default: estimated from mass and arm)")
      ->expected(3);
  auto* lift = cmd->add_option("--lift-coefficient", a->lift, "Thrust per rotor over w^2, b [N s^2/rad^2]");
  cmd->add_option("--thrust-to-weight", a->thrust_to_weight,
                  "Full-throttle thrust over weight (default 2; used when b is not given)")
      ->excludes(lift);
  cmd->add_option("--rotor-speed-max", a->rotor_speed_max, "Rotor speed limit [rad/s]")->capture_default_str();
  cmd->add_option("--drag-coefficient", a->drag, "Yaw torque per rotor over w^2, c [N m s^2/rad^2] (default 0.016 m b)");
  cmd->add_option("--gravity", a->gravity, "[m/s^2]")->capture_default_str();
  cmd->add_option("--mission", a->mission, "circle, figure8 (joined in flight) or hover (a step from rest)")
      ->capture_default_str();
  cmd->add_option("--radius", a->radius, "Circle radius or figure-eight half-width [m] (default 2)");
  cmd->add_option("--speed", a->speed, "Path speed [m/s]: a circle's, or a figure-eight's at its crossing (default: from thrust-to-weight)");
  cmd->add_option("--out", a->out, "File to write (default NAME.yaml)");
  AddForceFlag(cmd, &a->force);
  cmd->callback([&ctx, a] { ctx.action = [&ctx, a] { return RunInitCommand(*a, ctx); }; });
}

}  // namespace quadtune::cli
