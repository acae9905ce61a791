// Assurance throughput on problems/quad_450_envelope.yaml (quad_450's 20 s mission, two
// scenarios, with the shipped tuned gains problems/tuned/quad_450_gains.yaml): one member
// evaluation (the unit), a class guarantee of N = 1,375 members (epsilon 1%, beta 1e-6) and a
// 1,000-evaluation stress run, on all cores. The counters give each as a multiple of one
// member evaluation measured in the same run (`per_member_ratio`: wall time / (N x unit)).
// Aim (issue 14): each under 30 s on 2 cores.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <string>

#include "app/guarantee.h"
#include "app/stress.h"

namespace quadtune {
namespace {

std::string Root() {
  const char* root = std::getenv("QUADTUNE_SOURCE_DIR");
  return root ? root : ".";
}

const problem::Problem& Envelope() {
  static const problem::Problem p = [] {
    problem::Problem q = problem::LoadProblemFile(Root() + "/problems/quad_450_envelope.yaml");
    q.controller = problem::LoadGainsFile(Root() + "/problems/tuned/quad_450_gains.yaml");
    return q;
  }();
  return p;
}

double g_unit_seconds = 0.0;  // one member, measured by BM_OneMember (which runs first)

void BM_OneMember(benchmark::State& state) {
  const problem::Problem& p = Envelope();
  const auto req = app::RequirementsOf(p);
  const Eigen::VectorXd x = p.uncertainty.NominalMember();
  double total = 0.0;
  std::int64_t n = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(app::EvaluateMember(p, req, x, 0, false).margin);
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++n;
  }
  g_unit_seconds = total / static_cast<double>(n);
  state.counters["scenarios"] = static_cast<double>(p.scenarios.size());
}
BENCHMARK(BM_OneMember)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_Guarantee1375(benchmark::State& state) {
  app::GuaranteeInput in;
  in.problem = Envelope();
  in.epsilon = 0.01;
  in.beta = 1e-6;
  in.violations = 0;
  app::GuaranteeResult r;
  for (auto _ : state) r = app::RunGuarantee(in);
  state.counters["members"] = static_cast<double>(r.n);
  state.counters["threads"] = r.threads;
  state.counters["wall_s"] = r.wall_seconds;
  if (g_unit_seconds > 0.0) {
    state.counters["nominal_runs_equivalent"] = r.wall_seconds / g_unit_seconds;
    state.counters["per_member_ratio"] = r.wall_seconds / (static_cast<double>(r.n) * g_unit_seconds);
  }
}
BENCHMARK(BM_Guarantee1375)->Unit(benchmark::kSecond)->Iterations(1);

void BM_Stress1000(benchmark::State& state) {
  app::StressInput in;
  in.problem = Envelope();
  in.budget = 1000;
  app::StressResult r;
  for (auto _ : state) r = app::RunStress(in, nullptr, nullptr, nullptr);
  state.counters["evaluations"] = r.summary.evaluations;
  state.counters["threads"] = r.summary.threads;
  state.counters["wall_s"] = r.wall_seconds;
  state.counters["worst_margin"] = r.worst.margin;
  if (g_unit_seconds > 0.0) {
    state.counters["nominal_runs_equivalent"] = r.wall_seconds / g_unit_seconds;
    state.counters["per_member_ratio"] =
        r.wall_seconds / (static_cast<double>(r.summary.evaluations) * g_unit_seconds);
  }
}
BENCHMARK(BM_Stress1000)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace quadtune

BENCHMARK_MAIN();
