// Rotor mixer [HaPark2022, Eq. (3)]: [F, tau1, tau2, tau3] = M [w1^2 .. w4^2], its inverse, and
// a flag for commands that are not flyable (negative squared speed or above the limit).
#pragma once

#include <Eigen/Core>

#include "model/airframe.h"

namespace quadtune::model {

/// Squared rotor speeds a command needs, with flyability flags.
struct RotorCommand {
  Eigen::Vector4d w_squared = Eigen::Vector4d::Zero();  ///< w_i^2 [rad^2/s^2]; may be < 0.
  bool negative = false;     ///< Some w_i^2 < 0: the command needs a rotor to push down.
  bool above_limit = false;  ///< Some w_i^2 > w_max^2.
  [[nodiscard]] bool saturated() const { return negative || above_limit; }
};

/// M of (3).
[[nodiscard]] Eigen::Matrix4d MixerMatrix(const Airframe& airframe);

/// [F, tau] = M w^2  (3).
[[nodiscard]] Eigen::Vector4d MixForward(const Airframe& airframe, const Eigen::Vector4d& w_squared);

/// w^2 = M^-1 [F, tau], in closed form:
///   w1^2 = F/4b - tau2/2lb - tau3/4c,  w2^2 = F/4b - tau1/2lb + tau3/4c,
///   w3^2 = F/4b + tau2/2lb - tau3/4c,  w4^2 = F/4b + tau1/2lb + tau3/4c.
[[nodiscard]] RotorCommand MixInverse(const Airframe& airframe, double F, const Eigen::Vector3d& tau);

}  // namespace quadtune::model
