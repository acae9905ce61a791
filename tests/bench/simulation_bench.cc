// Benchmarks of the closed loop on the paper problem: one right-hand side, one 60 s simulation
// with RK4 at 1 ms and with Dormand-Prince at several tolerances. Counters report the work
// done (steps, RHS evaluations) and the steady RMSE each configuration reaches, so accuracy and
// speed are read side by side.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>

#include "control/dob_dsc_controller.h"
#include "cost/run.h"
#include "sim/simulate.h"
#include "naive_closed_loop.h"
#include "test_utils/paper_problem.h"

namespace quadtune {
namespace {

void BM_RightHandSide(benchmark::State& state) {
  const model::Airframe airframe = testing::PaperAirframe();
  const scenario::Scenario scenario = testing::PaperScenario();
  const control::DobDscController controller(control::DobDscGains::HaPark2022(), airframe);
  const sim::ClosedLoop loop(airframe, controller, scenario);
  sim::State x = loop.InitialState(), x_dot(loop.size());
  double t = 0.0;
  for (auto _ : state) {
    loop.Derivative(t, x, {}, &x_dot, nullptr);
    benchmark::DoNotOptimize(x_dot.data());
    t += 1e-3;
  }
}
BENCHMARK(BM_RightHandSide);

void RunPaper(benchmark::State& state, const sim::SimulationOptions& options) {
  const model::Airframe airframe = testing::PaperAirframe();
  const scenario::Scenario scenario = testing::PaperScenario();
  const control::DobDscController controller(control::DobDscGains::HaPark2022(), airframe);
  cost::MetricsOptions metrics;
  metrics.t_ss = 20.0;
  cost::RunOutput out;
  for (auto _ : state) {
    out = cost::RunScenario(airframe, controller, scenario, options, metrics, 0);
    // (DoNotOptimize on a double lvalue is miscompiled with Debian's benchmark 1.7 and GCC 12:
    // its "+r,m" constraint hands the double to a general register; use the address.)
    const cost::Metrics* m = &out.metrics;
    benchmark::DoNotOptimize(m);
    benchmark::ClobberMemory();
  }
  state.counters["steps"] = static_cast<double>(out.sim.steps);
  state.counters["rhs"] = static_cast<double>(out.sim.rhs_evaluations);
  state.counters["rmse_steady"] = out.metrics.rmse_steady;
  state.counters["completed"] = out.sim.status == sim::SimulationStatus::kCompleted ? 1.0 : 0.0;
  state.counters["sim_s_per_wall_s"] =
      benchmark::Counter(60.0 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_PaperRk4(benchmark::State& state) {
  sim::SimulationOptions o;
  o.duration = 60.0;
  o.step = static_cast<double>(state.range(0)) * 1e-4;  // step in units of 0.1 ms
  o.sample_period = o.step * std::ceil(1e-3 / o.step - 1e-9);
  RunPaper(state, o);
}
// 1 ms (the reference), and larger steps; sample period is the smallest multiple of the step >= 1 ms.
// RK4's stability bound here is about 2.8 / 100 1/s (the filters' Gamma = 0.01 s): 25 ms is the
// last step below it, 30 ms the first above (the run diverges; its status says so).
BENCHMARK(BM_PaperRk4)
    ->Arg(10)
    ->Arg(20)
    ->Arg(50)
    ->Arg(100)
    ->Arg(200)
    ->Arg(250)
    ->Arg(300)
    ->Unit(benchmark::kMillisecond);

/// The rotor chain's cost (docs/actuation.md) against the paper's ideal plant, RK4 at 1 ms over
/// 60 s: arg 0 ideal, 1 rotors ("+" layout, allocation and desaturation), 2 rotors with a 20 ms
/// motor lag (four more states). w_max is raised to 3000 rad/s so that the paper's commands stay
/// below the upper limit and the run completes (the lower limit still clips: the paper's gains
/// ask for negative w^2 on most samples).
void BM_PaperActuation(benchmark::State& state) {
  model::Airframe airframe = testing::PaperAirframe();
  if (state.range(0) > 0) {
    airframe.w_max = 3000.0;
    airframe.actuation.model = model::ActuationModel::kRotors;
  }
  if (state.range(0) > 1) airframe.motor_time_constant = 0.02;
  const scenario::Scenario scenario = testing::PaperScenario();
  const control::DobDscController controller(control::DobDscGains::HaPark2022(), airframe);
  sim::SimulationOptions o;
  o.duration = 60.0;
  o.step = 1e-3;
  cost::MetricsOptions metrics;
  metrics.t_ss = 20.0;
  cost::RunOutput out;
  for (auto _ : state) {
    out = cost::RunScenario(airframe, controller, scenario, o, metrics, 0);
    const cost::Metrics* m = &out.metrics;
    benchmark::DoNotOptimize(m);
    benchmark::ClobberMemory();
  }
  state.counters["completed"] = out.sim.status == sim::SimulationStatus::kCompleted ? 1.0 : 0.0;
  state.counters["rmse_steady"] = out.metrics.rmse_steady;
}
BENCHMARK(BM_PaperActuation)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_PaperDopri5(benchmark::State& state) {
  sim::SimulationOptions o;
  o.duration = 60.0;
  o.integrator = sim::IntegratorType::kDopri5;
  o.rtol = std::pow(10.0, -static_cast<double>(state.range(0)));
  o.atol = o.rtol * 1e-2;
  o.sample_period = static_cast<double>(state.range(1)) * 1e-3;
  RunPaper(state, o);
}
// (-log10 rtol, sample period in ms)
BENCHMARK(BM_PaperDopri5)
    ->Args({4, 1})
    ->Args({4, 10})
    ->Args({6, 1})
    ->Args({6, 10})
    ->Args({8, 10})
    ->Args({8, 1})  // the converged steady RMSE on the 1 ms grid (the table's reference)
    ->Unit(benchmark::kMillisecond);

// Like for like with tests/bench/numpy_paper.py's solve_ivp run: the same integration (rtol
// 1e-6, atol 1e-8, 1 ms grid) and the same output, the steady RMSE of the interpolated
// positions. The observer needs the plant state only, so samples between steps cost a dense
// interpolation and a reference evaluation, not a controller evaluation (as in SciPy).
class PositionRmse final : public sim::SampleObserver {
 public:
  void OnSample(std::int64_t /*k*/, const sim::Sample& s) override {
    if (s.t < 20.0 - 1e-9) return;
    sum_e2_ += (s.x.p - s.r.p).squaredNorm();
    ++n_;
  }
  [[nodiscard]] bool needs_controller() const override { return false; }
  [[nodiscard]] double rmse() const { return std::sqrt(sum_e2_ / static_cast<double>(n_)); }

 private:
  double sum_e2_ = 0.0;
  std::int64_t n_ = 0;
};

void BM_PaperDopri5PositionRmse(benchmark::State& state) {
  const model::Airframe airframe = testing::PaperAirframe();
  const scenario::Scenario scenario = testing::PaperScenario();
  const control::DobDscController controller(control::DobDscGains::HaPark2022(), airframe);
  const sim::ClosedLoop loop(airframe, controller, scenario);
  sim::SimulationOptions o;
  o.duration = 60.0;
  o.integrator = sim::IntegratorType::kDopri5;
  o.rtol = 1e-6;
  o.atol = 1e-8;
  o.sample_period = 1e-3;
  sim::SimulationResult res;
  double rmse = 0.0;
  for (auto _ : state) {
    PositionRmse obs;
    res = sim::Simulate(loop, o, &obs);
    rmse = obs.rmse();
    benchmark::ClobberMemory();
  }
  state.counters["steps"] = static_cast<double>(res.steps);
  state.counters["rhs"] = static_cast<double>(res.rhs_evaluations);
  state.counters["rmse_steady"] = rmse;
  state.counters["completed"] = res.ok() ? 1.0 : 0.0;
}
BENCHMARK(BM_PaperDopri5PositionRmse)->Unit(benchmark::kMillisecond);

// The same 60 s simulation written the direct way (naive_closed_loop.h), RK4 at 1 ms: the
// plain reference point for the speed-up ratios of the README.
void BM_PaperRk4Naive(benchmark::State& state) {
  double rmse = 0.0;
  for (auto _ : state) {
    rmse = bench::NaivePaperRmse(1e-3);
    benchmark::ClobberMemory();
  }
  state.counters["rmse_steady"] = rmse;
}
BENCHMARK(BM_PaperRk4Naive)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace quadtune

BENCHMARK_MAIN();
