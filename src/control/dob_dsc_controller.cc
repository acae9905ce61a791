#include "control/dob_dsc_controller.h"

#include <cmath>

namespace quadtune::control {

std::vector<ValidationError> DobDscGains::Validate(const std::string& prefix) const {
  std::vector<ValidationError> errors;
  auto check = [&](const std::string& name, const auto& v) {
    for (int i = 0; i < v.size(); ++i) {
      if (!(std::isfinite(v[i]) && v[i] > 0.0)) {
        errors.push_back({.key_path = prefix + name + "[" + std::to_string(i) + "]",
                          .message = "expected a finite gain > 0, got " + FormatNumber(v[i])});
      }
    }
  };
  check("K1", K1);
  check("K2", K2);
  check("K3", K3);
  check("L1", L1);
  check("L2", L2);
  check("Gamma_p", Gamma_p);
  check("Gamma1", Gamma1);
  check("Gamma2", Gamma2);
  if (!(std::isfinite(eps2) && eps2 > 0.0)) {
    errors.push_back({.key_path = prefix + "eps2",
                      .message = "expected a finite number > 0, got " + FormatNumber(eps2)});
  }
  return errors;
}

DobDscTerms<double> DobDscController::Terms(const model::RigidState& y,
                                            const scenario::ReferenceSample& r,
                                            const ControllerState& z) const {
  const Eigen::Matrix<double, 11, 1> z11 = z.head<11>();
  return ComputeDobDscTerms<double>(gains_, airframe_, y.p, y.p_dot, y.q, y.q_dot, r, z11);
}

ControllerState DobDscController::InitialState(double /*t*/, const model::RigidState& y,
                                               const scenario::ReferenceSample& r) const {
  ControllerState z = ControllerState::Zero(kStateSize);
  z.segment<3>(5) = -gains_.L1.cwiseProduct(y.p_dot);  // d_hat(0) = 0
  z.segment<3>(8) = -gains_.L2.cwiseProduct(y.q_dot);  // tau_hat(0) = 0
  // alpha_1 does not depend on the filter states, so one pass gives alpha_1(0).
  z.segment<2>(0) = Terms(y, r, z).alpha1;
  // With alphabar_1 = alpha_1 (w_1 = 0), alpha_2(0) follows.
  z.segment<3>(2) = Terms(y, r, z).alpha2;
  return z;
}

void DobDscController::Evaluate(double /*t*/, const model::RigidState& y,
                                const model::AngleTrig& trig, const scenario::ReferenceSample& r,
                                const ControllerState& z, ControlOutput* u,
                                ControllerState* z_dot, ControlSignals* signals) const {
  const Eigen::Matrix<double, 11, 1> z11 = z.head<11>();
  const DobDscTerms<double> o =
      ComputeDobDscTerms<double>(gains_, airframe_, y.p, y.p_dot, y.q, trig, y.q_dot, r, z11);
  u->F = o.F;
  u->tau = o.tau;
  if (z_dot != nullptr) {
    z_dot->resize(kStateSize);
    z_dot->segment<2>(0) = o.alphabar1_dot;
    z_dot->segment<3>(2) = o.alphabar2_dot;
    z_dot->segment<3>(5) = o.rho1_dot;
    z_dot->segment<3>(8) = o.rho2_dot;
  }
  if (signals != nullptr) {
    signals->d_hat = o.d_hat;
    signals->tau_hat = o.tau_hat;
    // Desired angles: alphabar_1 are the desired tan(phi), tan(theta) (Remark 3).
    signals->q_d = Eigen::Vector3d(std::atan(o.alphabar1[0]), std::atan(o.alphabar1[1]), r.psi);
  }
}

}  // namespace quadtune::control
