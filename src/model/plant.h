// The paper's plant [HaPark2022, Eqs. (1)-(2)]: translational dynamics in the inertial frame
// with Z-Y-X Euler angles, rotational dynamics with Euler-angle rates treated as body rates.
#pragma once

#include <cmath>
#include <type_traits>

#include <Eigen/Core>

#include "common/trig.h"
#include "model/airframe.h"

namespace quadtune::model {

/// Rigid-body state of the plant, also what a controller measures.
struct RigidState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();      ///< Position p = [x, y, z] [m], inertial.
  Eigen::Vector3d p_dot = Eigen::Vector3d::Zero();  ///< Velocity p' [m/s], inertial.
  Eigen::Vector3d q = Eigen::Vector3d::Zero();      ///< Euler angles [phi, theta, psi] [rad].
  Eigen::Vector3d q_dot = Eigen::Vector3d::Zero();  ///< Euler-angle rates q' [rad/s].

  bool operator==(const RigidState&) const = default;
};

/// Cosines and sines of the Euler angles q = [phi, theta, psi]: computed once per evaluation of
/// the closed loop and shared by the plant (1) and the controller ((5), (8), (16)) when the
/// controller measures the true angles (no attitude noise). Trigonometry was 45% of a
/// right-hand side (README "Speed").
template <typename T>
struct AngleTrigT {
  Eigen::Matrix<T, 3, 1> c, s;  ///< cos q_i, sin q_i.
  static AngleTrigT Of(const Eigen::Matrix<T, 3, 1>& q) {
    using std::cos;
    using std::sin;
    AngleTrigT a;
    for (int i = 0; i < 3; ++i) {
      if constexpr (std::is_same_v<T, double>) {
        const SinCosValue v = SinCos(q[i]);  // common/trig.h: within 1 ulp, no rounding-mode swap
        a.c[i] = v.c;
        a.s[i] = v.s;
      } else {  // autodiff types (certify/suprema.cc)
        a.c[i] = cos(q[i]);
        a.s[i] = sin(q[i]);
      }
    }
    return a;
  }
};
using AngleTrig = AngleTrigT<double>;

/// Third column of Rz(psi) Ry(theta) Rx(phi): the thrust direction in (1).
///   R(q) = [c_psi s_theta c_phi + s_psi s_phi, s_psi s_theta c_phi - c_psi s_phi, c_theta c_phi]
/// (the published second row "s_psi s_phi c_phi" is a typo; see equations.md).
template <typename T>
Eigen::Matrix<T, 3, 1> ThrustDirection(const AngleTrigT<T>& a) {
  const T c_phi = a.c[0], s_phi = a.s[0], c_theta = a.c[1], s_theta = a.s[1];
  const T c_psi = a.c[2], s_psi = a.s[2];
  return Eigen::Matrix<T, 3, 1>(c_psi * s_theta * c_phi + s_psi * s_phi,
                                s_psi * s_theta * c_phi - c_psi * s_phi, c_theta * c_phi);
}
template <typename T>
Eigen::Matrix<T, 3, 1> ThrustDirection(const Eigen::Matrix<T, 3, 1>& q) {
  return ThrustDirection(AngleTrigT<T>::Of(q));
}

/// Gyroscopic term of (2): C(q') = [(Jyy-Jzz) theta' psi', (Jzz-Jxx) phi' psi', (Jxx-Jyy) phi' theta'].
template <typename T>
Eigen::Matrix<T, 3, 1> Gyroscopic(const Eigen::Vector3d& J, const Eigen::Matrix<T, 3, 1>& q_dot) {
  return Eigen::Matrix<T, 3, 1>((J[1] - J[2]) * q_dot[1] * q_dot[2],
                                (J[2] - J[0]) * q_dot[0] * q_dot[2],
                                (J[0] - J[1]) * q_dot[0] * q_dot[1]);
}

/// Accelerations of the paper's plant:
///   p'' = R(q) F/m + d - G,  G = [0, 0, g]                         (1)
///   q'' = J^-1 C(q') + J^-1 tau + tau_d                            (2)
/// `d` [m/s^2] and `tau_d` [rad/s^2] are the disturbances at acceleration level.
void PlantAccelerations(const Airframe& airframe, const RigidState& x, double F,
                        const Eigen::Vector3d& tau, const Eigen::Vector3d& d,
                        const Eigen::Vector3d& tau_d, Eigen::Vector3d* p_ddot,
                        Eigen::Vector3d* q_ddot);
/// Same, with the sines and cosines of x.q given (`trig` must be AngleTrig::Of(x.q)).
void PlantAccelerations(const Airframe& airframe, const RigidState& x, const AngleTrig& trig,
                        double F, const Eigen::Vector3d& tau, const Eigen::Vector3d& d,
                        const Eigen::Vector3d& tau_d, Eigen::Vector3d* p_ddot,
                        Eigen::Vector3d* q_ddot);

}  // namespace quadtune::model
