// Frequency response of the DOB-DSC torque-observer loop [HaPark2022, (27)-(29)]. Along the
// closed loop, tautilde_d' = tau_d' - L2 tautilde_d - e3 (29) and e3' = -K3 e3 + tautilde_d - Y e2;
// dropping the coupling Y e2, each axis is linear and
//     tautilde_d(s) / tau_d(s) = s (s + K3) / (s^2 + (K3 + L2) s + K3 L2 + 1).
// Its gain at a disturbance frequency predicts the steady amplitude of tautilde_d.
#pragma once

#include <cmath>
#include <complex>

namespace quadtune::control {

/// |tautilde_d / tau_d| at angular frequency w [rad/s] for one axis with gains K3, L2.
inline double TorqueObserverResidualGain(double K3, double L2, double w) {
  const std::complex<double> s(0.0, w);
  return std::abs(s * (s + K3) / (s * s + (K3 + L2) * s + (K3 * L2 + 1.0)));
}

}  // namespace quadtune::control
