#include "scenario/reference.h"

#include <cmath>
#include <numbers>

namespace quadtune::scenario {

namespace {
SinusoidSignal Constant(double v) { return SinusoidSignal{.offset = v, .terms = {}}; }
SinusoidSignal Wave(double offset, double amplitude, double omega, double phase) {
  SinusoidSignal s{.offset = offset, .terms = {}};
  if (amplitude != 0.0) s.terms.push_back({amplitude, omega, phase});
  return s;
}
}  // namespace

Reference Reference::Setpoint(const Eigen::Vector3d& position, double yaw) {
  return Reference({Constant(position[0]), Constant(position[1]), Constant(position[2])},
                   Constant(yaw), "setpoint");
}

Reference Reference::Circle(const Eigen::Vector3d& center, double radius, double omega,
                            double yaw) {
  constexpr double kQuarter = std::numbers::pi / 2;  // cos(x) = sin(x + pi/2)
  return Reference({Wave(center[0], radius, omega, kQuarter), Wave(center[1], radius, omega, 0.0),
                    Constant(center[2])},
                   Constant(yaw), "circle");
}

Reference Reference::Lissajous(const Eigen::Vector3d& center, const Eigen::Vector3d& amplitude,
                               const Eigen::Vector3d& omega, const Eigen::Vector3d& phase,
                               double yaw) {
  return Reference({Wave(center[0], amplitude[0], omega[0], phase[0]),
                    Wave(center[1], amplitude[1], omega[1], phase[1]),
                    Wave(center[2], amplitude[2], omega[2], phase[2])},
                   Constant(yaw), "lissajous");
}

Reference Reference::HaPark2022() {
  constexpr double pi = std::numbers::pi;
  return Reference({Wave(0.0, 5.0, pi / 10.0, pi / 2.0), Wave(0.0, 4.0, pi / 10.0, 0.0),
                    Wave(0.0, 5.0, pi / 60.0, 0.0)},
                   Constant(pi / 4.0), "ha_park_2022");
}

ReferenceSample Reference::Sample(double t) const {
  ReferenceSample r;
  double d[4];
  for (int i = 0; i < 3; ++i) {
    p_[i].Derivatives(t, d);
    r.p[i] = d[0];
    r.v[i] = d[1];
    r.a[i] = d[2];
    r.j[i] = d[3];
  }
  psi_.Derivatives(t, d);
  r.psi = d[0];
  r.psi_dot = d[1];
  r.psi_ddot = d[2];
  r.psi_dddot = d[3];
  return r;
}

ReferenceBounds Reference::Bounds() const {
  ReferenceBounds b;
  for (int n = 0; n < 4; ++n) {
    const Eigen::Vector3d axis(p_[0].DerivativeBound(n), p_[1].DerivativeBound(n),
                               p_[2].DerivativeBound(n));
    b.p[n] = axis.norm();  // ||v|| <= ||(sup|v_x|, sup|v_y|, sup|v_z|)||
    b.psi[n] = psi_.DerivativeBound(n);
  }
  return b;
}

}  // namespace quadtune::scenario
