// Metrics of one closed-loop run, accumulated sample by sample (see README "Metrics" for the
// precise definitions; names here match the keys of metrics.json).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/airframe.h"
#include "sim/simulate.h"

namespace quadtune::cost {

struct MetricsOptions {
  double t_ss = 0.0;               ///< Start of the steady-state window [s], in [0, duration).
  double settling_band = 0.01;     ///< Attitude settling band on ||q - q_d|| [rad], > 0.
  bool keep_steady_errors = false; ///< Keep e_p samples of the window (Ceres residuals).
  bool operator==(const MetricsOptions&) const = default;
};

struct Metrics {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::string status = "not_run";  ///< "ok" or the stop reason of the run.
  std::string message;             ///< The simulator's message.
  double sim_seconds = 0.0;        ///< Simulated time reached [s].
  std::int64_t samples = 0;        ///< Samples seen.
  std::int64_t steady_samples = 0; ///< Samples in the steady-state window.
  double rmse_steady = kNaN;       ///< sqrt(mean ||p - p_r||^2) over [t_ss, T] [m].
  Eigen::Vector3d rmse_steady_axis = Eigen::Vector3d::Constant(kNaN);  ///< Per axis [m].
  double err_max_steady = kNaN;    ///< max ||p - p_r|| over [t_ss, T] [m].
  Eigen::Vector3d dtilde_max_steady = Eigen::Vector3d::Constant(kNaN);   ///< max |d_i - dhat_i| [m/s^2].
  Eigen::Vector3d tautilde_max_steady = Eigen::Vector3d::Constant(kNaN); ///< [rad/s^2].
  double thrust_min = kNaN, thrust_max = kNaN;  ///< Over the run [N].
  double thrust_rms = kNaN;                     ///< RMS of F over the run [N].
  Eigen::Vector3d torque_abs_max = Eigen::Vector3d::Constant(kNaN);  ///< max |tau_i| [N m].
  Eigen::Vector3d torque_rms = Eigen::Vector3d::Constant(kNaN);      ///< RMS of tau_i [N m].
  double tilt_max_deg = kNaN;      ///< max acos(cos phi cos theta) over the run [deg].
  double attitude_error_max = kNaN;  ///< max ||q - q_d|| over the run [rad].
  double settling_time_attitude = kNaN;  ///< First t after which ||q - q_d|| <= band [s].
  bool attitude_settled = false;   ///< False when the error is above the band at the end.
  double input_overshoot_thrust = kNaN;  ///< (max F - max_ss F) / max_ss F.
  Eigen::Vector3d input_overshoot_torque = Eigen::Vector3d::Constant(kNaN);  ///< Same per |tau_i|.
  double saturation_fraction = kNaN;     ///< Share of samples with a rotor out of range or F <= 0.
  /// Times of the first and last such sample [s]; NaN when there is none (not in metrics.json:
  /// they say when a saturation hard goal failed, for tune's diagnosis).
  double saturation_first_time = kNaN, saturation_last_time = kNaN;
  double thrust_nonpositive_fraction = kNaN;  ///< Share of samples with F <= 0.
  /// max over samples and rotors of w_i^2 / w_max^2 from (3)'s inverse: <= 1 means every command
  /// is within the rotor limit; 1 - rotor_usage_max is the thrust headroom of the busiest rotor.
  double rotor_usage_max = kNaN;
  /// min over samples and rotors of w_i^2 / w_max^2: < 0 means a rotor would have to push down.
  double rotor_usage_min = kNaN;
  std::vector<Eigen::Vector3d> steady_errors;  ///< e_p in the window, if kept.

  /// What the rotors realised (`actuation: rotors` only; `present` false for the ideal plant,
  /// and then absent from metrics.json). Commanded minus realised, over the run.
  struct Actuation {
    bool present = false;
    double unallocated_thrust_max = kNaN;  ///< max |F - F_realised| [N].
    double unallocated_thrust_rms = kNaN;  ///< RMS of F - F_realised [N].
    Eigen::Vector3d unallocated_torque_max = Eigen::Vector3d::Constant(kNaN);  ///< [N m].
    Eigen::Vector3d unallocated_torque_rms = Eigen::Vector3d::Constant(kNaN);  ///< [N m].
    double limited_fraction = kNaN;  ///< Share of samples with the allocator at a limit.
    std::vector<double> rotor_peak_usage;  ///< Per rotor, max w_i^2 / w_max,i^2 actually flown.
  } actuation;
};

/// Observer that accumulates Metrics; call Finish() after Simulate().
class MetricsAccumulator final : public sim::SampleObserver {
 public:
  MetricsAccumulator(const model::Airframe& airframe, const MetricsOptions& options);
  void OnSample(std::int64_t k, const sim::Sample& sample) override;
  [[nodiscard]] Metrics Finish(const sim::SimulationResult& result) const;

 private:
  model::Airframe airframe_;
  MetricsOptions options_;
  // The rotor layout's allocator when it is not the paper's "+" mixer (3) without an idle
  // speed, whose closed form MixInverse() keeps the commanded usage metrics bit for bit.
  std::optional<model::Allocator> allocator_;
  bool realised_ = false;  // actuation: rotors
  std::int64_t n_limited_ = 0;
  double unalloc_f_max_ = 0.0, unalloc_f2_ = 0.0;
  Eigen::Vector3d unalloc_tau_max_ = Eigen::Vector3d::Zero(), unalloc_tau2_ = Eigen::Vector3d::Zero();
  model::RotorVector peak_usage_, w2_max_;
  std::int64_t n_ = 0, n_ss_ = 0, n_sat_ = 0, n_nonpos_ = 0;
  double t_sat_first_ = Metrics::kNaN, t_sat_last_ = Metrics::kNaN;
  double usage_max_ = 0.0, usage_min_ = 0.0;
  double sum_e2_ = 0.0, err_max_ = 0.0, f_min_ = 0.0, f_max_ = 0.0, f_max_ss_ = 0.0, sum_f2_ = 0.0;
  // max tilt = acos(min cos(phi) cos(theta)): acos is decreasing, so one acos at Finish().
  double cos_tilt_min_ = 1.0;
  Eigen::Vector3d sum_e2_axis_ = Eigen::Vector3d::Zero(), dtilde_max_ = Eigen::Vector3d::Zero(),
                  tautilde_max_ = Eigen::Vector3d::Zero(), tau_max_ = Eigen::Vector3d::Zero(),
                  tau_max_ss_ = Eigen::Vector3d::Zero(), sum_tau2_ = Eigen::Vector3d::Zero();
  // Attitude error ||q - q_d||: its maximum, and for the settling time the first and last sample
  // times, whether the last sample was outside the band and the time of the sample after the
  // last one outside it (the settling time when the error stays inside from then on).
  double eq_max_ = 0.0, t_first_ = 0.0, t_last_ = 0.0, t_after_out_ = 0.0;
  bool any_out_ = false, last_out_ = false;
  std::vector<Eigen::Vector3d> steady_errors_;
};

}  // namespace quadtune::cost
