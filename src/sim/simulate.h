// Simulate(): integrates a ClosedLoop over [0, duration] (continuous: one ODE with the
// controller's states; sampled: zero-order hold at a control rate), hands every sample on the
// sample grid to an observer, and stops early with a status when the run goes wrong.
#pragma once

#include <cstdint>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include "common/errors.h"
#include "sim/closed_loop.h"

namespace quadtune::sim {

enum class LoopType { kContinuous, kSampled };
enum class IntegratorType { kRk4, kDopri5 };

[[nodiscard]] std::string_view ToString(LoopType loop);
[[nodiscard]] std::string_view ToString(IntegratorType integrator);

struct SimulationOptions {
  double duration = 10.0;      ///< Horizon T [s], > 0.
  LoopType loop = LoopType::kContinuous;
  IntegratorType integrator = IntegratorType::kRk4;
  double step = 1e-3;          ///< RK4 step [s]; first trial step of Dormand-Prince.
  double rtol = 1e-6;          ///< Dormand-Prince relative tolerance, > 0.
  double atol = 1e-8;          ///< Dormand-Prince absolute tolerance, > 0.
  double max_step = 0.05;      ///< Dormand-Prince largest step [s].
  double control_period = 2e-3;  ///< Sampled loop: period of the zero-order hold [s].
  double sample_period = 1e-3;   ///< Metrics sample grid [s].
  double noise_period = 0.0;     ///< Continuous loop: noise hold period [s]; 0 = `step`.
  double tilt_limit = 85.0 * std::numbers::pi / 180.0;  ///< Stop when the tilt exceeds it [rad].
  double position_error_limit = 100.0;  ///< Stop when ||p - p_r|| exceeds it [m].
  std::int64_t max_steps = 20'000'000;  ///< Stop after this many integrator steps.

  /// Hold period of measurement noise in the continuous loop [s].
  [[nodiscard]] double NoisePeriod() const { return noise_period > 0.0 ? noise_period : step; }

  /// Every inconsistent field, named under `prefix`.
  [[nodiscard]] std::vector<ValidationError> Validate(const std::string& prefix = "") const;

  bool operator==(const SimulationOptions&) const = default;
};

enum class SimulationStatus {
  kNotRun,
  kCompleted,           ///< Reached the horizon.
  kNonFinite,           ///< A state or command became NaN or Inf.
  kTiltLimit,           ///< Tilt acos(cos phi cos theta) exceeded the limit.
  kPositionErrorLimit,  ///< ||p - p_r|| exceeded the limit.
  kStepSizeUnderflow,   ///< The adaptive step fell below what double precision can resolve.
  kMaxSteps,            ///< Step budget exhausted.
};

/// "ok", "non_finite", "tilt_limit", ... (the `status` of metrics.json).
[[nodiscard]] std::string_view ToString(SimulationStatus status);

struct SimulationResult {
  SimulationStatus status = SimulationStatus::kNotRun;
  std::string message = "Simulate() was not called.";
  double t_end = 0.0;               ///< Last time reached [s].
  std::int64_t steps = 0;           ///< Accepted integrator steps.
  std::int64_t rejected_steps = 0;  ///< Dormand-Prince rejections.
  std::int64_t rhs_evaluations = 0;
  [[nodiscard]] bool ok() const { return status == SimulationStatus::kCompleted; }
};

/// Receives the samples at t = k sample_period, k = 0, 1, ... in order.
class SampleObserver {
 public:
  virtual ~SampleObserver() = default;
  virtual void OnSample(std::int64_t k, const Sample& sample) = 0;
  /// False for an observer that reads only `t`, `x` and `r` of a sample (a position RMSE, a
  /// state trace). Where a sample would cost an extra controller evaluation (Dormand-Prince's
  /// dense output between steps) Simulate() then skips it and leaves `u`, `s`, `d` and `tau_d`
  /// of those samples at their defaults. Where the controller runs anyway (RK4, the sampled
  /// loop, the ends of a hold period) samples stay complete.
  [[nodiscard]] virtual bool needs_controller() const { return true; }
};

/// Runs the loop. `observer` may be null. Numerical trouble is a status, never an exception.
/// @pre options.Validate() is empty (QUADTUNE_DEMAND'ed on the ratios it needs).
[[nodiscard]] SimulationResult Simulate(const ClosedLoop& loop, const SimulationOptions& options,
                                        SampleObserver* observer);

/// Tilt of the body z axis from the vertical, acos(cos phi cos theta) [rad].
[[nodiscard]] double Tilt(const Eigen::Vector3d& q);
/// cos(tilt) = cos phi cos theta (decreasing in the tilt: the largest tilt has the smallest).
[[nodiscard]] double CosTilt(const Eigen::Vector3d& q);

}  // namespace quadtune::sim
