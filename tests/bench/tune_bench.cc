// Tuning throughput on problems/ha_park_2022_tune.yaml: one objective evaluation, and Tune()
// with a fixed budget on 1 and 2 threads (evaluations per second; the ratio of the two is the
// parallel speed-up, measured in the same run). Scaling (issue 8): the cost of one objective
// evaluation against the number of scenarios and the horizon, and the cost of a local tuning
// run (LN_BOBYQA to xtol_rel 1e-3) against the number of tuned gains.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "certify/verify.h"
#include "problem/problem.h"
#include "tune/problem_objective.h"
#include "tune/tuner.h"

namespace quadtune {
namespace {

std::string TuneProblemPath() {
  const char* root = std::getenv("QUADTUNE_SOURCE_DIR");
  return std::string(root ? root : ".") + "/problems/ha_park_2022_tune.yaml";
}

const problem::Problem& TuneProblem() {
  static const problem::Problem p = problem::LoadProblemFile(TuneProblemPath());
  return p;
}

const std::string& TuneProblemText() {
  static const std::string text = [] {
    std::ifstream in(TuneProblemPath());
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }();
  return text;
}

/// Replaces the first occurrence of `from` (which must exist).
std::string Replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos) throw std::runtime_error("tune_bench: not in the problem: " + from);
  return text.replace(at, from.size(), to);
}

/// The tuning problem with `scenarios` copies of its nominal scenario (each a different name),
/// horizon `duration` (steady window from duration / 3) and the gains' ties set per name.
problem::Problem Variant(int scenarios, double duration, const std::string& untie = "") {
  std::string t = TuneProblemText();
  t = Replaced(t, "  duration: 60 ", "  duration: " + std::to_string(duration) + " ");
  t = Replaced(t, "  steady_state_from: 20 ",
               "  steady_state_from: " + std::to_string(duration / 3.0) + " ");
  // The untied gains: "K1 K2 ..." get tie: none.
  std::istringstream names(untie);
  for (std::string name; names >> name;) {
    const std::size_t at = t.find("    " + name + ": {");
    if (at == std::string::npos) throw std::runtime_error("tune_bench: no gain " + name);
    const std::size_t tie = t.find("tie: all", at);
    t.replace(tie, 8, "tie: none");
  }
  const std::size_t first = t.find("  - name: nominal");
  const std::string scenario = t.substr(first);
  for (int i = 1; i < scenarios; ++i) {
    t += Replaced(scenario, "  - name: nominal", "  - name: copy" + std::to_string(i));
  }
  return problem::LoadProblemString(t, "ha_park_2022_tune (bench variant)");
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
  o.starts = static_cast<int>(state.range(1));
  o.stages = {{"GN_CRS2_LM", 40}, {"LN_BOBYQA", 20}};
  int evaluations = 0;
  // Busy share of the threads: CPU time of the process (all threads) over threads x wall time.
  // Below 1 when a thread waits (for the slower start, or the serial initial evaluation); it
  // does not move with the VM's speed, which the evaluations/s of separate runs do.
  const std::clock_t cpu0 = std::clock();
  const auto wall0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    const tune::TuneSummary s =
        tune::Tune(fn, space, space.Extract(p.controller), o, nullptr, nullptr, nullptr);
    evaluations += s.evaluations;
  }
  const double cpu_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  state.counters["evaluations_per_s"] =
      benchmark::Counter(evaluations, benchmark::Counter::kIsRate);
  state.counters["thread_utilization"] = cpu_s / (static_cast<double>(o.threads) * wall_s);
}
// {threads, starts}: the problem's 2 starts (one per thread: the slower start sets the time),
// and 4 starts (a thread that finishes early takes the next one).
BENCHMARK(BM_TuneThroughput)
    ->Args({1, 2})
    ->Args({2, 2})
    ->Args({1, 4})
    ->Args({2, 4})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// One objective evaluation of Variant(scenarios, horizon): args {scenarios, horizon [s],
/// parallel}. With parallel = 1 the scenarios of the evaluation run on all cores (OpenMP).
void BM_ScalingObjective(benchmark::State& state) {
  const problem::Problem p =
      Variant(static_cast<int>(state.range(0)), static_cast<double>(state.range(1)));
  const cost::ObjectiveProblem objective{p.airframe, p.scenarios, p.simulation, p.metrics,
                                         p.tuning.objective};
  const bool parallel = state.range(2) != 0;
  for (auto _ : state) {
    const tune::Evaluation e = tune::EvaluateGains(objective, p.controller, parallel);
    benchmark::DoNotOptimize(&e);
    benchmark::ClobberMemory();
  }
  state.counters["scenarios"] = static_cast<double>(state.range(0));
  state.counters["horizon_s"] = static_cast<double>(state.range(1));
  state.counters["parallel"] = static_cast<double>(state.range(2));
}
BENCHMARK(BM_ScalingObjective)
    ->Args({1, 60, 0})
    ->Args({2, 60, 0})
    ->Args({4, 60, 0})
    ->Args({2, 60, 1})
    ->Args({4, 60, 1})
    ->Args({1, 15, 0})
    ->Args({1, 30, 0})
    ->Args({1, 120, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// A local tuning run (LN_BOBYQA from the paper's gains, xtol_rel 1e-3, budget 2000, one
/// start, one thread) on a 20 s horizon with n tuned parameters: arg = index into the ties.
void BM_ScalingGains(benchmark::State& state) {
  static const char* const kUntie[] = {"", "K1 K2", "K1 K2 K3 L1", "K1 K2 K3 L1 L2 Gamma_p",
                                       "K1 K2 K3 L1 L2 Gamma_p Gamma1 Gamma2"};
  const problem::Problem p = Variant(1, 20.0, kUntie[state.range(0)]);
  const cost::ObjectiveProblem objective{p.airframe, p.scenarios, p.simulation, p.metrics,
                                         p.tuning.objective};
  const tune::SearchSpace space(p.tuning.parameters);
  const tune::ObjectiveFn fn = tune::MakeProblemObjective(objective, p.controller, space);
  tune::TunerOptions o = p.tuning.tuner;
  o.threads = 1;
  o.starts = 1;
  o.xtol_rel = 1e-3;
  o.stages = {{"LN_BOBYQA", 2000}};
  int evaluations = 0;
  for (auto _ : state) {
    const tune::TuneSummary s =
        tune::Tune(fn, space, space.Extract(p.controller), o, nullptr, nullptr, nullptr);
    evaluations = s.evaluations;
  }
  state.counters["parameters"] = static_cast<double>(space.size());
  state.counters["evaluations"] = static_cast<double>(evaluations);
}
BENCHMARK(BM_ScalingGains)->DenseRange(0, 4)->Unit(benchmark::kMillisecond)->UseRealTime()
    ->Iterations(1);

/// One set-sampled certificate (`quadtune verify`) of problems/hover_450_certified.yaml, as
/// committed: 0.2 s refutation run at RK4 1e-7 s, mu_2 grid 16 + 6 refinements, 2000 samples
/// and 3 local maximisations of 400 evaluations per suprema estimate; one thread.
void BM_SetSampledCertificate(benchmark::State& state) {
  const char* root = std::getenv("QUADTUNE_SOURCE_DIR");
  const problem::Problem p = problem::LoadProblemFile(
      std::string(root ? root : ".") + "/problems/hover_450_certified.yaml");
  const certify::VerifyInput in = problem::VerifyInputOf(p, 1);
  std::string verdict;
  for (auto _ : state) {
    const certify::Certificate c = certify::Verify(in);
    verdict = c.verdict;
    benchmark::DoNotOptimize(&c);
  }
  state.SetLabel(verdict);
}
BENCHMARK(BM_SetSampledCertificate)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace quadtune

BENCHMARK_MAIN();
