// quadtune evaluate PROBLEM [--gains F] [--threads N]
// The tuning objective as a line protocol on stdin/stdout (app/evaluate.h): for outside
// optimisers and the peer benchmark. Writes no files.
#include <iostream>

#include <CLI/CLI.hpp>

#include "app/evaluate.h"
#include "cli/commands.h"
#include "tune/parallel.h"

namespace quadtune::cli {

namespace {

struct EvaluateArgs {
  std::string problem_file, gains_file;
  long long threads = 0;
};

}  // namespace

void AddEvaluateCommand(CLI::App& app, Context& ctx) {
  auto args = std::make_shared<EvaluateArgs>();
  auto* cmd = app.add_subcommand(
      "evaluate",
      "Evaluate the tuning objective at points read from stdin, one line of u in [0,1]^n each "
      "(the first line written describes the search space)");
  cmd->add_option("problem", args->problem_file, "Problem YAML with a tuning section")->required();
  cmd->add_option("--gains", args->gains_file, "Gains YAML replacing the problem's controller");
  cmd->add_option("--threads", args->threads, "Threads per evaluation (0: all cores)");
  cmd->callback([args, &ctx] {
    ctx.action = [args, &ctx] {
      const int threads = CheckedThreads(args->threads);
      tune::LimitThreads(threads);
      const problem::Problem p = LoadProblemWithGains(args->problem_file, args->gains_file);
      const auto setup = app::TuningSetup::Make(p, args->gains_file);
      app::EvaluateStream(*setup, std::cin, ctx.out, "stdin", tune::ResolveThreads(threads) > 1);
      return 0;
    };
  });
}

}  // namespace quadtune::cli
