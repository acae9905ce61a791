// Step-response numbers of a setpoint scenario, as PX4 autotune and systune users read them:
// rise time, overshoot and settling time of each position axis, from a trace.
//
// The step is the initial offset: the vehicle starts at p(0) and the reference holds the
// setpoint p_r, so the error e = p - p_r starts at e(0) and should go to 0. On each axis with
// |e(0)| above a threshold, the normalised response is y(t) = 1 - e(t) / e(0) (0 at the start,
// 1 on the setpoint), and:
//   rise time      t(y first reaches 0.9) - t(y first reaches 0.1), crossings interpolated
//                  linearly between samples;
//   overshoot      max(0, max_t y(t) - 1), as a share of |e(0)|;
//   settling time  the first time after which |1 - y| stays within the band (2%), found
//                  between samples by linear interpolation; unsettled when the last sample is
//                  outside the band.
// The numbers are as fine as the trace: a crossing is exact to within one sample period for a
// signal that is not linear between samples.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace quadtune::report {

struct StepResponse {
  double step = 0.0;                     ///< e(0) = p(0) - p_r [m]; the size of the step.
  std::optional<double> rise_time;       ///< 10% to 90% [s]; nullopt if 90% is never reached.
  double overshoot = 0.0;                ///< Share of |e(0)| past the setpoint (0.1 is 10%).
  std::optional<double> settling_time;   ///< [s]; nullopt if the last sample is outside the band.
  double final_error = 0.0;              ///< e at the last sample [m].
};

/// The step response of one axis from samples (t_i, e_i) of the error, t increasing. nullopt
/// when there is no step to measure: fewer than two samples, or |e(0)| <= `min_step`.
/// `band` is the settling band as a share of |e(0)| (0.02 for 2%).
[[nodiscard]] std::optional<StepResponse> MeasureStep(const std::vector<double>& t,
                                                      const std::vector<double>& e,
                                                      double min_step, double band = 0.02);

}  // namespace quadtune::report
