#include "control/rb_smc_controller.h"

#include <cmath>

namespace quadtune::control {

std::string_view ToString(RbSmcSwitching v) { return v == RbSmcSwitching::kSgn ? "sgn" : "tanh"; }
std::string_view ToString(RbSmcThrustInversion v) {
  return v == RbSmcThrustInversion::kExact ? "exact" : "attitude_coupled";
}
std::string_view ToString(RbSmcAttitudeDerivatives v) {
  return v == RbSmcAttitudeDerivatives::kZero ? "zero" : "filter";
}

bool ParseRbSmcOption(std::string_view s, RbSmcSwitching* out) {
  if (s == "tanh") {
    *out = RbSmcSwitching::kTanh;
  } else if (s == "sgn") {
    *out = RbSmcSwitching::kSgn;
  } else {
    return false;
  }
  return true;
}

bool ParseRbSmcOption(std::string_view s, RbSmcThrustInversion* out) {
  if (s == "attitude_coupled") {
    *out = RbSmcThrustInversion::kAttitudeCoupled;
  } else if (s == "exact") {
    *out = RbSmcThrustInversion::kExact;
  } else {
    return false;
  }
  return true;
}

bool ParseRbSmcOption(std::string_view s, RbSmcAttitudeDerivatives* out) {
  if (s == "filter") {
    *out = RbSmcAttitudeDerivatives::kFilter;
  } else if (s == "zero") {
    *out = RbSmcAttitudeDerivatives::kZero;
  } else {
    return false;
  }
  return true;
}

std::vector<ValidationError> RbSmcGains::Validate(const std::string& prefix) const {
  std::vector<ValidationError> errors;
  auto bad = [&](const std::string& key, double v, bool allow_zero) {
    if (std::isfinite(v) && (v > 0.0 || (allow_zero && v == 0.0))) return;
    errors.push_back({.key_path = prefix + key,
                      .message = std::string(allow_zero ? "expected a finite gain >= 0, got "
                                                        : "expected a finite gain > 0, got ") +
                                 FormatNumber(v)});
  };
  auto check = [&](const std::string& name, const Eigen::Vector3d& v, bool allow_zero) {
    for (int i = 0; i < 3; ++i) bad(name + "[" + std::to_string(i) + "]", v[i], allow_zero);
  };
  check("l1", l1, false);
  check("l2", l2, false);
  check("eta", eta, true);  // eta = 0 is pure backstepping
  bad("delta_p", delta_p, false);
  check("c", c, false);
  check("eps", eps, true);  // eps = 0 leaves the linear k s term
  check("k", k, false);
  bad("delta_a", delta_a, false);
  bad("omega_n", omega_n, false);
  bad("zeta", zeta, false);
  return errors;
}

RbSmcTerms<double> RbSmcController::Terms(const model::RigidState& y,
                                          const scenario::ReferenceSample& r,
                                          const ControllerState& z) const {
  const Eigen::Vector4d z4 = z.head<4>();
  return ComputeRbSmcTerms<double>(gains_, airframe_, y.p, y.p_dot, y.q, y.q_dot, r, z4);
}

ControllerState RbSmcController::InitialState(double /*t*/,
                                              const model::RigidState& y,
                                              const scenario::ReferenceSample& r) const {
  ControllerState z = ControllerState::Zero(kStateSize);
  // (phi_d, theta_d) do not depend on z, so one pass gives them; the filter starts on them, at
  // rest, so that q_f'' = 0 at t = 0.
  z.head<2>() = Terms(y, r, z).q_cmd;
  return z;
}

void RbSmcController::Evaluate(double /*t*/,
                               const model::RigidState& y,
                               const model::AngleTrig& /*trig*/,
                               const scenario::ReferenceSample& r,
                               const ControllerState& z,
                               ControlOutput* u,
                               ControllerState* z_dot,
                               ControlSignals* signals) const {
  const RbSmcTerms<double> o = Terms(y, r, z);
  u->F = o.F;
  u->tau = o.tau;
  if (z_dot != nullptr) {
    z_dot->resize(kStateSize);
    z_dot->segment<2>(0) = o.q_f_dot;
    z_dot->segment<2>(2) = o.q_f_ddot;
  }
  if (signals != nullptr) {
    // No observer: the estimates are zero by definition.
    signals->d_hat.setZero();
    signals->tau_hat.setZero();
    signals->q_d = o.q_d;
  }
}

}  // namespace quadtune::control
