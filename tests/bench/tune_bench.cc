// Tuning throughput on problems/ha_park_2022_tune.yaml: one objective evaluation, and Tune()
// with a fixed budget on 1 and 2 threads (evaluations per second; the ratio of the two is the
// parallel speed-up, measured in the same run).
#include <benchmark/benchmark.h>

#include <cstdlib>

#include "problem/problem.h"
#include "tune/problem_objective.h"
#include "tune/tuner.h"

namespace quadtune {
namespace {

const problem::Problem& TuneProblem() {
  static const problem::Problem p = [] {
    const char* root = std::getenv("QUADTUNE_SOURCE_DIR");
    return problem::LoadProblemFile(std::string(root ? root : ".") +
                                    "/problems/ha_park_2022_tune.yaml");
  }();
  return p;
}

void BM_ObjectiveEvaluation(benchmark::State& state) {
  const problem::Problem& p = TuneProblem();
  const cost::ObjectiveProblem objective{p.airframe, p.scenarios, p.simulation, p.metrics,
                                         p.tuning.objective};
  for (auto _ : state) {
    const tune::Evaluation e = tune::EvaluateGains(objective, p.controller, false);
    benchmark::DoNotOptimize(&e);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ObjectiveEvaluation)->Unit(benchmark::kMillisecond);

void BM_TuneThroughput(benchmark::State& state) {
  const problem::Problem& p = TuneProblem();
  const cost::ObjectiveProblem objective{p.airframe, p.scenarios, p.simulation, p.metrics,
                                         p.tuning.objective};
  const tune::SearchSpace space(p.tuning.parameters);
  const tune::ObjectiveFn fn = tune::MakeProblemObjective(objective, p.controller, space);
  tune::TunerOptions o = p.tuning.tuner;
  o.threads = static_cast<int>(state.range(0));
  o.starts = 2;
  o.stages = {{"GN_CRS2_LM", 40}, {"LN_BOBYQA", 20}};
  int evaluations = 0;
  for (auto _ : state) {
    const tune::TuneSummary s =
        tune::Tune(fn, space, space.Extract(p.controller), o, nullptr, nullptr, nullptr);
    evaluations += s.evaluations;
  }
  state.counters["evaluations_per_s"] =
      benchmark::Counter(evaluations, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TuneThroughput)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace quadtune

BENCHMARK_MAIN();
