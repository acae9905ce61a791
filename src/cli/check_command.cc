// quadtune check PROBLEM [--gains FILE]: parse and validate, print the resolved problem.
#include <CLI/CLI.hpp>

#include "app/diagnose.h"
#include "cli/commands.h"

namespace quadtune::cli {

void AddCheckCommand(CLI::App& app, Context& ctx) {
  auto problem_file = std::make_shared<std::string>();
  auto gains_file = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "check",
      "Parse and validate PROBLEM (and --gains FILE) and print the fully resolved problem, every\n"
      "default written out, then (as YAML comments) the derived quantities: thrust-to-weight, hover\n"
      "margin, torque authority, the reference's start against the initial state, the thrust and\n"
      "tilt the mission needs; and warnings on the pitfalls they show. Exit code 0 when valid\n"
      "(warnings included), 2 with every error found otherwise.");
  cmd->add_option("PROBLEM", *problem_file, "Problem file (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--gains", *gains_file, "Gains file replacing the problem's gains")
      ->check(CLI::ExistingFile);
  cmd->callback([&ctx, problem_file, gains_file] {
    ctx.action = [&ctx, problem_file, gains_file] {
      const problem::Problem p = LoadProblemWithGains(*problem_file, *gains_file);
      ctx.out << problem::SaveProblemString(p) << app::FormatDiagnosis(app::Diagnose(p));
      return kExitOk;
    };
  });
}

}  // namespace quadtune::cli
