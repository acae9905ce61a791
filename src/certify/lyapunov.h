// The Lyapunov function of Theorem 1 of [HaPark2022] and the error coordinates it is made of,
// and the inverse map: a closed-loop state built from error coordinates by undoing the
// definitions (8)-(11), (15), (16), (22), (28) -- how set-sampled evidence visits Q1 x Q2.
#pragma once

#include <Eigen/Core>

#include "control/dob_dsc_controller.h"
#include "model/airframe.h"
#include "scenario/reference.h"
#include "sim/closed_loop.h"

namespace quadtune::certify {

/// Number of error coordinates in V_T: e_1, e_2, e_3 (3 each), w_1 (2), w_2, dtilde,
/// tautilde_d (3 each).
inline constexpr int kErrorDims = 20;
using ErrorVector = Eigen::Matrix<double, kErrorDims, 1>;

struct ErrorCoordinates {
  Eigen::Vector3d e1 = Eigen::Vector3d::Zero(), e2 = Eigen::Vector3d::Zero(),
                  e3 = Eigen::Vector3d::Zero();
  Eigen::Vector2d w1 = Eigen::Vector2d::Zero();
  Eigen::Vector3d w2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d d_tilde = Eigen::Vector3d::Zero();    ///< d - d_hat [m/s^2].
  Eigen::Vector3d tau_tilde = Eigen::Vector3d::Zero();  ///< tau_d - tau_hat [rad/s^2].
  Eigen::Vector3d e_p = Eigen::Vector3d::Zero();        ///< p - p_r (not in V_T) [m].

  /// [e1, e2, e3, w1, w2, dtilde, tautilde].
  [[nodiscard]] ErrorVector Packed() const;
  static ErrorCoordinates Unpack(const ErrorVector& v, const Eigen::Vector3d& e_p);
  /// V_T = (|e1|^2 + |dtilde|^2 + |e2|^2 + |e3|^2 + |tautilde|^2 + |w1|^2 + |w2|^2) / 2.
  [[nodiscard]] double VT() const { return Packed().squaredNorm() / 2.0; }
};

/// The 23-number closed-loop state p, p', q, q', alphabar_1, alphabar_2, rho_1, rho_2.
using LoopState = sim::State;

/// V_T from the law's terms and the true disturbances at the same time.
[[nodiscard]] double LyapunovVT(const control::DobDscTerms<double>& terms,
                                const Eigen::Vector3d& d, const Eigen::Vector3d& tau_d);

/// Error coordinates of a closed-loop state (true, noise-free) at reference sample r with true
/// disturbances d, tau_d.
[[nodiscard]] ErrorCoordinates ErrorsOf(const control::DobDscGains& gains,
                                        const model::Airframe& airframe, const LoopState& x,
                                        const scenario::ReferenceSample& r,
                                        const Eigen::Vector3d& d, const Eigen::Vector3d& tau_d);

/// The state whose error coordinates are `c`: psi = e_23 + psi_r; p = p_r + e_p;
/// p' = p_r' + Phi e_1 - Gamma_p e_p; dhat = d - dtilde; thetabar = e_22 + alpha_12 + w_12
/// (alpha_12 does not depend on thetabar); phibar = e_21 + alpha_11 + w_11; alphabar_1 =
/// alpha_1 + w_1; alphabar_2 = alpha_2 + w_2; q' = e_3 + alphabar_2; tauhat = tau_d - tautilde.
/// Returns false (x untouched) when zeta = 0 there: alpha_1, hence the tilt, is undefined.
bool StateFromErrors(const control::DobDscGains& gains, const model::Airframe& airframe,
                     const ErrorCoordinates& c, const scenario::ReferenceSample& r,
                     const Eigen::Vector3d& d, const Eigen::Vector3d& tau_d, LoopState* x);

/// The law's terms at a full state (no noise).
[[nodiscard]] control::DobDscTerms<double> TermsAt(const control::DobDscGains& gains,
                                                   const model::Airframe& airframe,
                                                   const LoopState& x,
                                                   const scenario::ReferenceSample& r);

}  // namespace quadtune::certify
