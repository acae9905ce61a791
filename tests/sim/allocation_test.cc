// The closed loop's hot path allocates nothing per step (issue 8): a run of 3 s makes exactly
// as many heap allocations as a run of 1 s, for every integrator and loop type, with and
// without measurement noise. Counted by replacing the global operator new in this binary.
#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include <gtest/gtest.h>

#include "control/dob_dsc_controller.h"
#include "sim/closed_loop.h"
#include "sim/simulate.h"
#include "test_utils/paper_problem.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// GCC 12 warns (-Wmismatched-new-delete) on free() in a replacement operator delete because
// it cannot see that the matching operator new is the malloc-based one just above.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace quadtune::sim {
namespace {

/// Observes every sample and keeps nothing.
class Discard final : public SampleObserver {
 public:
  void OnSample(std::int64_t /*k*/, const Sample& s) override { last_t = s.t; }
  double last_t = 0.0;
};

/// Heap allocations made by one run of `duration` seconds.
long AllocationsOfARun(SimulationOptions o, double duration, bool noisy) {
  const model::Airframe a = quadtune::testing::PaperAirframe();
  scenario::Scenario s = quadtune::testing::PaperScenario();
  if (noisy) {
    s.noise.q_variance = 1e-3;
    s.noise.q_dot_variance = 1e-3;
  }
  const control::DobDscController c(control::DobDscGains::HaPark2022(), a);
  const ClosedLoop loop(a, c, s);
  o.duration = duration;
  Discard observer;
  const long before = g_allocations.load();
  const SimulationResult r = Simulate(loop, o, &observer);
  const long after = g_allocations.load();
  EXPECT_EQ(r.status, SimulationStatus::kCompleted) << r.message;
  EXPECT_NEAR(observer.last_t, duration, 1e-9);
  return after - before;
}

struct Config {
  const char* name;
  SimulationOptions options;
};

std::vector<Config> Configs() {
  SimulationOptions rk4;
  rk4.step = 1e-3;
  SimulationOptions dopri5 = rk4;
  dopri5.integrator = IntegratorType::kDopri5;
  SimulationOptions sampled = rk4;
  sampled.loop = LoopType::kSampled;
  sampled.control_period = 2e-3;
  sampled.sample_period = 2e-3;
  SimulationOptions sampled_dopri5 = sampled;
  sampled_dopri5.integrator = IntegratorType::kDopri5;
  return {{"continuous rk4", rk4},
          {"continuous dopri5", dopri5},
          {"sampled rk4", sampled},
          {"sampled dopri5", sampled_dopri5}};
}

TEST(HotPathAllocation, ALongerRunMakesNoMoreAllocations) {
  for (const Config& c : Configs()) {
    for (const bool noisy : {false, true}) {
      const long one = AllocationsOfARun(c.options, 1.0, noisy);
      const long three = AllocationsOfARun(c.options, 3.0, noisy);
      // Thousands of steps more must cost zero allocations more.
      EXPECT_EQ(three, one) << c.name << (noisy ? ", noisy" : "");
    }
  }
}

TEST(HotPathAllocation, TheCounterSeesAllocations) {
  // The planted fault: an allocation made between the two loads is counted.
  const long before = g_allocations.load();
  auto* p = new std::vector<double>(1000);
  const long after = g_allocations.load();
  delete p;
  EXPECT_GE(after - before, 2);  // the vector object and its buffer
}

}  // namespace
}  // namespace quadtune::sim
