// Reference trajectory p_r(t), psi_r(t) with analytic derivatives up to order three and bounds
// on each (Assumption 2 of [HaPark2022]). Setpoint, circle, Lissajous/figure-eight and the
// paper's trajectory are all special cases of per-axis sums of sinusoids.
#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

#include "scenario/sinusoid.h"

namespace quadtune::scenario {

/// Reference and its derivatives at one time.
template <typename T>
struct ReferenceSampleT {
  Eigen::Matrix<T, 3, 1> p, v, a, j;  ///< p_r, p_r', p_r'', p_r''' [m, m/s, m/s^2, m/s^3].
  T psi, psi_dot, psi_ddot, psi_dddot;  ///< psi_r and its derivatives [rad, rad/s, ...].
};
using ReferenceSample = ReferenceSampleT<double>;

/// Bounds over all t of the norms of p_r and its derivatives, and of |psi_r| and its.
struct ReferenceBounds {
  std::array<double, 4> p{};    ///< sup ||d^n p_r/dt^n||, n = 0..3.
  std::array<double, 4> psi{};  ///< sup |d^n psi_r/dt^n|, n = 0..3.
  /// mu_1 of Assumption 2: sum of all eight bounds.
  [[nodiscard]] double mu1() const {
    return p[0] + p[1] + p[2] + p[3] + psi[0] + psi[1] + psi[2] + psi[3];
  }
};

/// Per-axis sinusoid sums for x, y, z and psi.
class Reference {
 public:
  Reference() = default;
  Reference(std::array<SinusoidSignal, 3> p, SinusoidSignal psi, std::string kind)
      : p_(std::move(p)), psi_(std::move(psi)), kind_(std::move(kind)) {}

  /// Hold p_r = position, psi_r = yaw.
  static Reference Setpoint(const Eigen::Vector3d& position, double yaw);
  /// Horizontal circle of `radius` about `center` at angular rate `omega` [rad/s].
  static Reference Circle(const Eigen::Vector3d& center, double radius, double omega, double yaw);
  /// p_r,i = center_i + amplitude_i sin(omega_i t + phase_i); a figure-eight is
  /// omega = [w, 2w, 0].
  static Reference Lissajous(const Eigen::Vector3d& center, const Eigen::Vector3d& amplitude,
                             const Eigen::Vector3d& omega, const Eigen::Vector3d& phase,
                             double yaw);
  /// Section 4 of [HaPark2022]: p_r = [5 cos(pi t/10), 4 sin(pi t/10), 5 sin(pi t/60)], psi_r = pi/4.
  static Reference HaPark2022();

  [[nodiscard]] ReferenceSample Sample(double t) const;
  [[nodiscard]] ReferenceBounds Bounds() const;
  [[nodiscard]] const std::array<SinusoidSignal, 3>& position() const { return p_; }
  [[nodiscard]] const SinusoidSignal& yaw() const { return psi_; }
  /// How it was specified ("setpoint", "circle", "lissajous", "sinusoids", "ha_park_2022").
  [[nodiscard]] const std::string& kind() const { return kind_; }

  /// Equal signals (how they were specified, `kind`, does not matter).
  bool operator==(const Reference& o) const { return p_ == o.p_ && psi_ == o.psi_; }

 private:
  std::array<SinusoidSignal, 3> p_{};
  SinusoidSignal psi_{};
  std::string kind_ = "setpoint";
};

}  // namespace quadtune::scenario
