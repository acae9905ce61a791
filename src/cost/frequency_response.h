// DisturbanceFrequencyResponse(): how the DOB-DSC closed loop of [HaPark2022] rejects a
// sinusoidal disturbance, frequency by frequency -- the disturbance-rejection response systune
// and PX4's autotune plot. At each angular frequency w it gives the closed forms of the two
// observers' residuals and measures, on the real closed loop (plant, law, actuation, loop type
// and integrator of the problem), the steady gains from a disturbance to the observer's error
// and to the tracking error.
//
// Closed forms (one axis, linear about hover at psi = 0; s = jw).
//
//   Torque observer (control/observer_response.h): (29) gives tautilde_d' = tau_d' - L2
//   tautilde_d - e3, and e3' = -K3 e3 + tautilde_d - Y e2 along the loop (24), (27); dropping
//   the coupling Y e2,
//       tautilde_d / tau_d = s (s + K3) / (s^2 + (K3 + L2) s + K3 L2 + 1).
//
//   Force observer, derived the same way. (16)-(17): dhat' = L1 dtilde + Phi(psi) e1, so
//       dtilde' = d' - L1 dtilde - Phi(psi) e1,
//   and (12) with the thrust and virtual control (15) gives
//       e1' = -K1 e1 + Phi(psi) dtilde + c,
//       c = [(e22 + w12) zeta - psi' e12,  (e21 + w11) zeta Sq_theta + psi' e11,  0],
//   the coupling to the attitude loop (c_3 = 0: e13' = -k13 e13 + dtilde_3 is exact while
//   eps_1 != 0). At psi = 0, Phi = diag(1, -1, 1); with u_i = (Phi e1)_i each axis i reads
//   dtilde_i' = d_i' - L1i dtilde_i - u_i and, dropping c, u_i' = -K1i u_i + dtilde_i. So
//       dtilde_i / d_i = s (s + K1i) / (s^2 + (K1i + L1i) s + K1i L1i + 1),
//   the torque form with (K3, L2) -> (K1, L1). On z nothing was dropped: the closed form is
//   the loop's response (ideal actuation, plant = model), and with (8), u_3 = e_z' + gp3 e_z,
//       e_z / d_z = s / ((s + gp3) (s^2 + (K13 + L13) s + K13 L13 + 1)).
//
//   Size of the dropped coupling. Keep it (small angles, Y = 1, zeta = g, the DSC filters
//   settled: w1 = w2 = 0). Then u_i = G(s) dtilde_i with G = 1/(s + K1 + zeta^2 H(s)), where H
//   is the pitch (or roll) chain e2 -> e3 -> tautilde_d of (19)-(29): H = 1/(s + K2 + P),
//   P = 1/(s + K3 + 1/(s + L2)). P and H are positive real (sums and inverses of positive-real
//   functions), so Re 1/G >= K1 and |G| <= 1/K1. The closed form has G0 = 1/(s + K1) instead,
//   and R / R0 - 1 = (G0 - G) / (s + L1 + G) for the residuals R = s / (s + L1 + G) and
//   R0 = s / (s + L1 + G0); with Re G >= 0,
//       | |R| / |R0| - 1 | <= (1/K1 + 1/|jw + K1|) / max(L1, |jw + L1| - 1/K1)
//   (ObserverCouplingBound). The torque residual is the same with (K3, L2): there e3 =
//   G tautilde_d with G = 1/(s + K3 + H'), H' = 1/(s + K2 + zeta^2 P'), P' = 1/(s + K1 +
//   1/(s + L1)) the roll chain through the y position loop, again positive real.
//
// Measurement. From rest at a hover setpoint (p_r = 0, psi_r = 0; the plant is the model), the
// loop flies d = [A sin wt, 0, A sin wt] and tau_d = [A_tau sin wt, 0, 0] in one run: about
// hover x-pitch, y-roll and z are decoupled, and a product of two signals at w has no part at
// w, so the channels meet at w only at third order in A. After the transient, the steady
// sinusoid at w of each signal is fitted by least squares (FitSinusoid) over a whole number of
// periods, and its amplitude divided by A.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "control/controller_spec.h"
#include "model/airframe.h"
#include "sim/simulate.h"

namespace quadtune::cost {

/// |dtilde_i / d_i|(jw) of the force observer (16)-(17) on one axis with gains K1 = k1i and
/// L1 = L1i, dropping the attitude coupling (exact on z for the ideal plant):
/// |s (s + K1) / (s^2 + (K1 + L1) s + K1 L1 + 1)|.
[[nodiscard]] double ForceObserverResidualGain(double K1, double L1, double w);

/// |e_z / d_z|(jw) [m per m/s^2] of the z axis, (8) and (12)-(17), exact for the loop about
/// hover: |s / ((s + gp3) (s^2 + (K13 + L13) s + K13 L13 + 1))|.
[[nodiscard]] double VerticalPositionErrorGain(double gp3, double K13, double L13, double w);

/// Bound on | |R| / |R0| - 1 |, R the residual of an observer with its attitude coupling kept,
/// R0 its closed form (header comment): (1/K + 1/|jw + K|) / max(L, |jw + L| - 1/K), with
/// (K, L) = (K1, L1) for the force observer and (K3, L2) for the torque observer.
[[nodiscard]] double ObserverCouplingBound(double K, double L, double w);

/// y(t) ~ offset + amplitude sin(w t + phase), by least squares on [1, sin wt, cos wt].
struct SinusoidFit {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double amplitude = kNaN;  ///< >= 0, in the unit of y.
  double phase = kNaN;      ///< [rad], in (-pi, pi].
  double offset = kNaN;     ///< In the unit of y.
  double residual_rms = kNaN;  ///< RMS of y minus the fit.
};

/// Fits y(t) at angular frequency w [rad/s]. NaN fields when there are fewer than 3 samples,
/// the sizes differ, or the regressors are degenerate (a window far shorter than a period).
[[nodiscard]] SinusoidFit FitSinusoid(const std::vector<double>& t, const std::vector<double>& y,
                                      double w);

/// Share of the hover headroom a default amplitude takes (FrequencyResponseOptions): small
/// enough that the loop stays in its linear range and away from the rotor limits.
inline constexpr double kDefaultAmplitudeShare = 0.05;

struct FrequencyResponseOptions {
  /// A of the force disturbances on x and z [m/s^2]; 0: kDefaultAmplitudeShare of the smaller
  /// of the up and down collective headroom about hover, per unit mass.
  double force_amplitude = 0.0;
  /// A_tau of the roll torque disturbance [rad/s^2]; 0: kDefaultAmplitudeShare of the roll
  /// torque headroom about hover, over Jxx.
  double torque_amplitude = 0.0;
  /// Longest run per frequency [s]. A frequency whose transient and one period do not fit is a
  /// failed point; DefaultFrequencyGrid() keeps a period within half of it.
  double max_duration = 150.0;
  /// Most integrator steps per run (RK4 steps, RK4 substeps of the sampled loop, or accepted
  /// Dormand-Prince steps; also capped by the simulation's max_steps): a fixed-step loop that
  /// needs more is a failed point before it runs, an adaptive one that takes more stops. 5e5
  /// RK4 steps of the 23-state loop take about 0.4 s.
  std::int64_t max_steps = 500'000;
  /// Runs at a tenth of the amplitudes after a run whose command saturates a rotor, at most
  /// this many times (the last run is kept, saturated or not).
  int saturation_retries = 2;
};

/// One disturbance channel at one frequency. `model`, `bound` and `error_model` are closed
/// forms; the measured gains are steady amplitudes over the amplitude injected.
struct ChannelResponse {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double model = kNaN;  ///< Closed form of |observer error / disturbance| [1].
  /// ObserverCouplingBound, relative to `model` (0 on z: exact). For the paper's plant
  /// (`actuation: ideal`) in the continuous loop; rotors (allocation, lag) and the sampled
  /// loop's hold are outside it.
  double bound = kNaN;
  /// Closed form of |tracking error / disturbance|: z only (VerticalPositionErrorGain).
  std::optional<double> error_model;
  std::optional<double> observer;  ///< Measured |d - dhat| / A or |tau_d - tauhat_d| / A_tau [1].
  /// Measured |p - p_r| / A [m per m/s^2] (force) or |phi - phi_d| / A_tau [rad per rad/s^2]
  /// (torque), phi_d = atan(alphabar_11) (Remark 3), as the attitude metrics use it.
  std::optional<double> error;
};

struct FrequencyPoint {
  double w = 0.0;  ///< Angular frequency [rad/s].
  ChannelResponse force_x;      ///< d on x: (K1, L1)[0], position error on x.
  ChannelResponse force_z;      ///< d on z: (K1, L1)[2], position error on z.
  ChannelResponse torque_roll;  ///< tau_d on roll: (K3, L2)[0], attitude error on roll.
  double force_amplitude = 0.0;   ///< A of the kept run [m/s^2].
  double torque_amplitude = 0.0;  ///< A_tau of the kept run [rad/s^2].
  double duration = 0.0;      ///< Simulated time of the kept run [s].
  double fit_from = 0.0;      ///< Start of the fitted window [s] (whole periods to `duration`).
  /// The kept run's command left a rotor's range (its saturation_fraction > 0).
  bool saturated = false;
  double rotor_usage_max = std::numeric_limits<double>::quiet_NaN();  ///< Of the kept run.
  std::string failure;  ///< Why nothing was measured (empty when measured).
  [[nodiscard]] bool measured() const { return failure.empty(); }
};

/// Log-spaced frequencies from a tenth of the slowest to ten times the fastest corner of the
/// gains [rad/s]: Gamma_p, K1, K2, K3, L1, L2 and the observers' sqrt(K L + 1), every axis (the
/// DSC filters 1/Gamma_i are left out: both residuals are ~1 well below them). The lower end is
/// raised, if need be, so that a period is at most half of options.max_duration. `points` >= 2.
[[nodiscard]] std::vector<double> DefaultFrequencyGrid(const control::DobDscGains& gains,
                                                       const FrequencyResponseOptions& options = {},
                                                       int points = 11);

/// The response at each of `w` [rad/s], in order. `simulation` is the problem's (loop,
/// integrator, tolerances, step, control period, limits); its duration and sample period are
/// chosen per frequency (frequency_response.cc says how). Never throws for a bad input or a run
/// that goes wrong: such a point has a `failure`. A controller other than dob_dsc fails every
/// point.
[[nodiscard]] std::vector<FrequencyPoint> DisturbanceFrequencyResponse(
    const model::Airframe& airframe, const control::ControllerSpec& controller,
    const sim::SimulationOptions& simulation, const std::vector<double>& w,
    const FrequencyResponseOptions& options = {});

}  // namespace quadtune::cost
