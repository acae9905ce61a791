// DobDscController: the disturbance-observer-based dynamic surface controller of [HaPark2022],
// equation by equation, with the paper's typos fixed and each fix argued beside the code it
// changes (README "Notation" lists them).
//
// Internal state z (11 numbers): [alphabar_1 (2), alphabar_2 (3), rho_1 (3), rho_2 (3)].
// The law is a template on the scalar type so that forward-mode differentiation (ceres::Jet) can
// evaluate alpha_1' and alpha_2' exactly along the flow for the certificate.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/errors.h"
#include "control/controller.h"
#include "model/airframe.h"
#include "model/plant.h"

namespace quadtune::control {

/// Design constants of [HaPark2022]; all diagonal gains are stored as their diagonals.
struct DobDscGains {
  Eigen::Vector3d K1 = Eigen::Vector3d::Constant(3.0);  ///< K_1 = diag(k11, k12, k13) [1/s], (15).
  Eigen::Vector3d K2 = Eigen::Vector3d::Constant(5.0);  ///< K_2 [1/s], (22).
  Eigen::Vector3d K3 = Eigen::Vector3d::Constant(5.0);  ///< K_3 [1/s], (27).
  Eigen::Vector3d L1 = Eigen::Vector3d::Constant(10.0);  ///< L_1 observer gain [1/s], (16).
  Eigen::Vector3d L2 = Eigen::Vector3d::Constant(10.0);  ///< L_2 observer gain [1/s], (28).
  Eigen::Vector3d Gamma_p = Eigen::Vector3d::Ones();      ///< Gamma_p [1/s], (8).
  Eigen::Vector2d Gamma1 = Eigen::Vector2d::Constant(0.01);  ///< Filter time constants [s], (11).
  Eigen::Vector3d Gamma2 = Eigen::Vector3d::Constant(0.01);  ///< Filter time constants [s], (11).
  double eps2 = 0.5;  ///< eps_2 of (15) [m/s^2], the value of zeta when eps_1 = 0.

  /// The gains of Section 4 of [HaPark2022].
  static DobDscGains HaPark2022() { return DobDscGains{}; }

  /// Every non-finite or non-positive entry, named under `prefix` (e.g. "controller.gains.").
  [[nodiscard]] std::vector<ValidationError> Validate(const std::string& prefix = "") const;

  bool operator==(const DobDscGains&) const = default;
};

/// Every intermediate quantity of the law at one point, in the paper's symbols.
template <typename T>
struct DobDscTerms {
  using V2 = Eigen::Matrix<T, 2, 1>;
  using V3 = Eigen::Matrix<T, 3, 1>;
  V3 e_p, e_p_dot;           ///< e_p = p - p_r and its rate, (8).
  V3 e_1, e_2, e_3;          ///< Errors (8)-(10).
  V2 alpha1, alphabar1, w1;  ///< Virtual control (15), its filtered value, w_1 (11).
  V3 alpha2, alphabar2, w2;  ///< Virtual control (22), its filtered value, w_2 (11).
  V3 d_hat, tau_hat;         ///< Observer estimates (16), (28).
  V3 Y;                      ///< diag of Y(q) = diag(sec^2 phi, sec^2 theta, 1), (19).
  V3 f1;                     ///< [f11, f12, f13] of (12).
  T phibar, thetabar;        ///< (5).
  T Sq_phi, Sq_theta;        ///< sqrt(1 + phibar^2), sqrt(1 + thetabar^2), (6).
  T eps1, zeta;              ///< (15).
  T F;                       ///< Thrust (15) [N].
  V3 tau;                    ///< Torque (27) [N m].
  V3 C;                      ///< C(q') of (2) at the measured rates.
  V2 alphabar1_dot;          ///< -Gamma_1^-1 w_1.
  V3 alphabar2_dot;          ///< -Gamma_2^-1 w_2.
  V3 rho1_dot, rho2_dot;     ///< (16), (28).
};

/// Evaluates (8)-(28) at measured (p, p', q, q'), reference r and internal state z, with the
/// sines and cosines of q given (`trig` must be model::AngleTrigT<T>::Of(q)).
template <typename T>
DobDscTerms<T> ComputeDobDscTerms(const DobDscGains& k, const model::Airframe& airframe,
                                  const Eigen::Matrix<T, 3, 1>& p,
                                  const Eigen::Matrix<T, 3, 1>& p_dot,
                                  const Eigen::Matrix<T, 3, 1>& q,
                                  const model::AngleTrigT<T>& trig,
                                  const Eigen::Matrix<T, 3, 1>& q_dot,
                                  const scenario::ReferenceSampleT<T>& r,
                                  const Eigen::Matrix<T, 11, 1>& z) {
  using std::sqrt;
  using V3 = Eigen::Matrix<T, 3, 1>;
  DobDscTerms<T> o;
  // One sine and cosine per angle serve (5) and R(q) of (16).
  const T c_phi = trig.c[0], s_phi = trig.s[0];
  const T c_theta = trig.c[1], s_theta = trig.s[1];
  const T c_psi = trig.c[2], s_psi = trig.s[2];
  // (5)-(6)
  o.phibar = s_phi / c_phi;
  o.thetabar = s_theta / c_theta;
  o.Sq_phi = sqrt(T(1.0) + o.phibar * o.phibar);
  o.Sq_theta = sqrt(T(1.0) + o.thetabar * o.thetabar);
  // (8): e_1 = Phi(psi)(e_p' + Gamma_p e_p), Phi = [[c, s, 0], [s, -c, 0], [0, 0, 1]].
  o.e_p = p - r.p;
  o.e_p_dot = p_dot - r.v;
  const V3 s = o.e_p_dot + k.Gamma_p.cast<T>().cwiseProduct(o.e_p);
  o.e_1 = V3(c_psi * s[0] + s_psi * s[1], s_psi * s[0] - c_psi * s[1], s[2]);
  // Observers (16), (28): d_hat = rho_1 + L_1 p',  tau_hat = rho_2 + L_2 q'.
  const V3 rho1 = z.template segment<3>(5), rho2 = z.template segment<3>(8);
  o.d_hat = rho1 + k.L1.cast<T>().cwiseProduct(p_dot);
  o.tau_hat = rho2 + k.L2.cast<T>().cwiseProduct(q_dot);
  // (12): f_11, f_12, f_13.
  const T ax = k.Gamma_p[0] * o.e_p_dot[0] - r.a[0];
  const T ay = k.Gamma_p[1] * o.e_p_dot[1] - r.a[1];
  o.f1 = V3(c_psi * ax + s_psi * ay, s_psi * ax - c_psi * ay,
            -airframe.g - r.a[2] + k.Gamma_p[2] * o.e_p_dot[2]);
  // (15): eps_1, zeta, F, alpha_1.
  o.eps1 = -k.K1[2] * o.e_1[2] - o.f1[2] - o.d_hat[2];
  o.zeta = (o.eps1 == T(0.0)) ? T(k.eps2) : o.eps1;  // zeta = eps1 + eps2 (1 - |sgn eps1|)
  o.F = airframe.m * o.zeta * o.Sq_theta * o.Sq_phi;
  o.alpha1[0] = (-k.K1[1] * o.e_1[1] - o.f1[1] - o.d_hat[0] * s_psi + o.d_hat[1] * c_psi) /
                (o.zeta * o.Sq_theta);
  o.alpha1[1] = (-k.K1[0] * o.e_1[0] - o.f1[0] - o.d_hat[0] * c_psi - o.d_hat[1] * s_psi) / o.zeta;
  // (11): filters Gamma_i alphabar_i' + alphabar_i = alpha_i.
  o.alphabar1 = z.template segment<2>(0);
  o.alphabar2 = z.template segment<3>(2);
  o.w1 = o.alphabar1 - o.alpha1;
  o.alphabar1_dot = -o.w1.cwiseQuotient(k.Gamma1.cast<T>());
  // (9), (19).
  o.e_2 = V3(o.phibar - o.alphabar1[0], o.thetabar - o.alphabar1[1], q[2] - r.psi);
  o.Y = V3(T(1.0) + o.phibar * o.phibar, T(1.0) + o.thetabar * o.thetabar, T(1.0));
  // (22): alpha_2 = Y^-1 (-K_2 e_2 - [Gamma_1^-1 w_1; -psi_r'] - [e12 zeta Sq_theta; e11 zeta; 0]).
  const V3 filter_term(-o.alphabar1_dot[0], -o.alphabar1_dot[1], -r.psi_dot);
  const V3 coupling(o.e_1[1] * o.zeta * o.Sq_theta, o.e_1[0] * o.zeta, T(0.0));
  o.alpha2 = (-k.K2.cast<T>().cwiseProduct(o.e_2) - filter_term - coupling).cwiseQuotient(o.Y);
  o.w2 = o.alphabar2 - o.alpha2;
  o.alphabar2_dot = -o.w2.cwiseQuotient(k.Gamma2.cast<T>());
  // (10)
  o.e_3 = q_dot - o.alphabar2;
  // (27): tau = J (-K_3 e_3 - tau_hat - Gamma_2^-1 w_2 - Y e_2) - C(q').
  o.C = model::Gyroscopic<T>(airframe.J, q_dot);
  const V3 J = airframe.J.cast<T>();
  o.tau = J.cwiseProduct(-k.K3.cast<T>().cwiseProduct(o.e_3) - o.tau_hat + o.alphabar2_dot -
                         o.Y.cwiseProduct(o.e_2)) -
          o.C;
  // (16): rho_1' = -L_1 R(q) F/m - L_1 d_hat + Phi(psi) e_1 + L_1 G.
  const V3 R(c_psi * s_theta * c_phi + s_psi * s_phi, s_psi * s_theta * c_phi - c_psi * s_phi,
             c_theta * c_phi);  // R(q) of (1), as model::ThrustDirection
  V3 G(T(0.0), T(0.0), T(airframe.g));
  const V3 Phi_e1(c_psi * o.e_1[0] + s_psi * o.e_1[1], s_psi * o.e_1[0] - c_psi * o.e_1[1],
                  o.e_1[2]);
  o.rho1_dot = k.L1.cast<T>().cwiseProduct(G - R * (o.F / airframe.m) - o.d_hat) + Phi_e1;
  // (28): rho_2' = -L_2 J^-1 (tau + C(q')) - L_2 tau_hat + e_3.
  o.rho2_dot = -k.L2.cast<T>().cwiseProduct((o.tau + o.C).cwiseQuotient(J) + o.tau_hat) + o.e_3;
  return o;
}

/// Evaluates (8)-(28) at measured (p, p', q, q'), reference r and internal state z.
template <typename T>
DobDscTerms<T> ComputeDobDscTerms(const DobDscGains& k, const model::Airframe& airframe,
                                  const Eigen::Matrix<T, 3, 1>& p,
                                  const Eigen::Matrix<T, 3, 1>& p_dot,
                                  const Eigen::Matrix<T, 3, 1>& q,
                                  const Eigen::Matrix<T, 3, 1>& q_dot,
                                  const scenario::ReferenceSampleT<T>& r,
                                  const Eigen::Matrix<T, 11, 1>& z) {
  return ComputeDobDscTerms<T>(k, airframe, p, p_dot, q, model::AngleTrigT<T>::Of(q), q_dot, r,
                               z);
}

class DobDscController final : public Controller {
 public:
  static constexpr int kStateSize = 11;
  /// `airframe` is the controller's model (m, J, g); the plant may differ.
  DobDscController(const DobDscGains& gains, const model::Airframe& airframe)
      : gains_(gains), airframe_(airframe) {}

  [[nodiscard]] std::string_view name() const override { return "dob_dsc"; }
  [[nodiscard]] int state_size() const override { return kStateSize; }
  /// alphabar_1(0) = alpha_1(0), then alphabar_2(0) = alpha_2(0) with w_1 = 0;
  /// rho_1(0) = -L_1 p'(0), rho_2(0) = -L_2 q'(0) so that d_hat(0) = tau_hat(0) = 0.
  [[nodiscard]] ControllerState InitialState(double t, const model::RigidState& y,
                                             const scenario::ReferenceSample& r) const override;
  using Controller::Evaluate;
  void Evaluate(double t, const model::RigidState& y, const model::AngleTrig& trig,
                const scenario::ReferenceSample& r, const ControllerState& z, ControlOutput* u,
                ControllerState* z_dot, ControlSignals* signals) const override;

  /// All terms of the law at a point (double).
  [[nodiscard]] DobDscTerms<double> Terms(const model::RigidState& y,
                                          const scenario::ReferenceSample& r,
                                          const ControllerState& z) const;

  [[nodiscard]] const DobDscGains& gains() const { return gains_; }
  [[nodiscard]] const model::Airframe& airframe() const { return airframe_; }

 private:
  DobDscGains gains_;
  model::Airframe airframe_;
};

}  // namespace quadtune::control
