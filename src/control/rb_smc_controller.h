// RbSmcController: the paper's comparison controller, "robust backstepping sliding mode control
// (RB-SMC) [36]" of Section 4 of [HaPark2022], reconstructed as argued below.
//
// RECONSTRUCTION. [36] is, with high confidence, F. Chen, R. Jiang, K. Zhang, B. Jiang, G. Tao,
// "Robust Backstepping Sliding-Mode Control and Observer-Based Fault Estimation for a Quadrotor
// UAV", IEEE Trans. Industrial Electronics 63(8), 5044-5056, 2016. Its full text was not
// available; its abstract fixes only the structure (backstepping on the position loop producing
// thrust and desired attitude, regular sliding mode on the attitude inner loop, stability
// subsystem by subsystem). The law below is the standard form of that structure written for the
// paper's plant (1)-(2); it is not a transcription of [36]'s equations. Every choice rbsmc.md
// marks (option) is an RbSmcOptions field, set in the problem file.
//
// Outer loop, per axis j in {x, y, z} (backstepping):
//   z1 = j_r - j,   z2 = j' - j_r' - l1 z1
//   v  = j_r'' - l1 (z2 + l1 z1) + z1 - l2 z2 - eta sw_p(z2)
// Thrust and desired attitude (thrust_inversion):
//   attitude_coupled: F = m (v_z + g) / (c_phi c_theta)   (measured phi, theta)
//                     u = m v / F,  phi_d = asin(u_x s_psir - u_y c_psir),
//                     theta_d = asin((u_x c_psir + u_y s_psir) / c_phi_d)
//   exact:            F = m |[v_x, v_y, v_z + g]|,  phi_d as above,
//                     theta_d = atan2(v_x c_psir + v_y s_psir, v_z + g)
//   psi_d = psi_r; asin arguments clamped to [-1, 1]. Where F == 0 exactly (no thrust direction)
//   u is taken as 0, so the law stays finite.
// Command filter (attitude_derivatives), second order on phi_d and theta_d:
//   qf'' = omega_n^2 (q_cmd - qf) - 2 zeta omega_n qf'
//   filter: the inner loop tracks (qf, psi_r) with rates (qf', psi_r') and accelerations
//           (qf'', psi_r''); zero: it tracks (q_cmd, psi_r) with rates (0, 0, psi_r') and
//           accelerations (0, 0, psi_r'') (psi_r's derivatives are known exactly, so only those
//           of the computed angles are zeroed).
// Inner loop, per angle i in {phi, theta, psi} (sliding mode):
//   e = q_d - q,  s = e' + c e
//   tau = J (q_d'' + c e' + eps sw_a(s) + k s) - C(q')    which gives s' = -eps sw_a(s) - k s -
//   tau_d
// Switching function (switching): sw(s) = tanh(s / delta) (the paper's variant, delta_p for the
// outer loop, delta_a for the inner one) or sgn(s) (sgn(0) = 0; the deltas are then unused).
//
// Internal state z (4 numbers): [phi_f, theta_f, phi_f', theta_f'], the command filter's values
// and rates. The size does not depend on the options: with attitude_derivatives = zero the filter
// still runs (z' is the same) but the law does not read it.
//
// Signals: RB-SMC has no disturbance observer, so ControlSignals::d_hat and ::tau_hat are always
// zero. ControlSignals::q_d is what the inner loop tracks: (phi_f, theta_f, psi_r) with the filter,
// (phi_d, theta_d, psi_r) with zero derivatives.
//
// The law is a template on the scalar type so that forward-mode differentiation can evaluate
// s' (and anything else) exactly along the flow.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "common/errors.h"
#include "control/controller.h"
#include "model/airframe.h"
#include "model/plant.h"

namespace quadtune::control {

/// sw(s) of both loops.
enum class RbSmcSwitching { kTanh, kSgn };
/// How (F, phi_d, theta_d) are obtained from the virtual accelerations v.
enum class RbSmcThrustInversion { kAttitudeCoupled, kExact };
/// Where q_d' and q_d'' of phi_d, theta_d come from.
enum class RbSmcAttitudeDerivatives { kFilter, kZero };

/// The (option) choices of rbsmc.md. Problem-file spellings: switching tanh|sgn,
/// thrust_inversion attitude_coupled|exact, attitude_derivatives filter|zero.
struct RbSmcOptions {
  RbSmcSwitching switching = RbSmcSwitching::kTanh;  ///< The paper's variant.
  RbSmcThrustInversion thrust_inversion = RbSmcThrustInversion::kAttitudeCoupled;
  RbSmcAttitudeDerivatives attitude_derivatives = RbSmcAttitudeDerivatives::kFilter;
  bool operator==(const RbSmcOptions&) const = default;
};

/// Problem-file spelling of each option value.
[[nodiscard]] std::string_view ToString(RbSmcSwitching v);
[[nodiscard]] std::string_view ToString(RbSmcThrustInversion v);
[[nodiscard]] std::string_view ToString(RbSmcAttitudeDerivatives v);
/// Parses a problem-file spelling; false (and *out untouched) when it is not one.
bool ParseRbSmcOption(std::string_view s, RbSmcSwitching* out);
bool ParseRbSmcOption(std::string_view s, RbSmcThrustInversion* out);
bool ParseRbSmcOption(std::string_view s, RbSmcAttitudeDerivatives* out);

/// Tunables of RB-SMC (diagonal gains stored as their diagonals) and its options. The defaults
/// are the hand-picked starting gains of problems/ha_park_2022_rbsmc.yaml (the paper gives none:
/// "trial and error"); the reasons for each value are given there.
struct RbSmcGains {
  Eigen::Vector3d l1 = Eigen::Vector3d::Constant(3.0);   ///< Outer z1 gain [1/s], > 0.
  Eigen::Vector3d l2 = Eigen::Vector3d::Constant(0.2);   ///< Outer z2 gain [1/s], > 0.
  Eigen::Vector3d eta = Eigen::Vector3d::Constant(4.0);  ///< Outer switching gain [m/s^2], >= 0
                                                         ///< (0: pure backstepping).
  double delta_p = 0.08;                                 ///< Outer boundary layer [m/s], > 0.
  Eigen::Vector3d c = Eigen::Vector3d::Constant(20.0);   ///< Sliding surface slope [1/s], > 0.
  Eigen::Vector3d eps = Eigen::Vector3d::Constant(8.0);  ///< Inner switching gain [rad/s^2], >= 0.
  Eigen::Vector3d k = Eigen::Vector3d::Constant(20.0);   ///< Inner linear gain [1/s], > 0.
  double delta_a = 0.1;                                  ///< Inner boundary layer [rad/s], > 0.
  double omega_n = 60.0;  ///< Command filter natural frequency [rad/s], > 0.
  double zeta = 1.0;      ///< Command filter damping ratio [-], > 0.
  RbSmcOptions options;   ///< Discrete choices (not tunables).

  /// The starting gains of problems/ha_park_2022_rbsmc.yaml (the defaults above).
  static RbSmcGains StartingGains() { return RbSmcGains{}; }

  /// Every non-finite or out-of-range entry, named under `prefix` (e.g. "controller.gains.").
  [[nodiscard]] std::vector<ValidationError> Validate(const std::string& prefix = "") const;

  bool operator==(const RbSmcGains&) const = default;
};

/// sw(s): tanh(s / delta) or sgn(s) with sgn(0) = 0.
template <typename T>
T RbSmcSwitch(RbSmcSwitching kind, const T& s, double delta) {
  using std::tanh;
  if (kind == RbSmcSwitching::kSgn) return s > T(0.0) ? T(1.0) : (s < T(0.0) ? T(-1.0) : T(0.0));
  return tanh(s / delta);
}

/// Every intermediate quantity of the law at one point, in rbsmc.md's symbols.
template <typename T>
struct RbSmcTerms {
  using V2 = Eigen::Matrix<T, 2, 1>;
  using V3 = Eigen::Matrix<T, 3, 1>;
  V3 z1, z2;                  ///< Outer-loop errors j_r - j and j' - j_r' - l1 z1.
  V3 sw_p;                    ///< sw(z2), outer loop.
  V3 v;                       ///< Virtual accelerations [m/s^2].
  T F;                        ///< Thrust [N].
  T u_x, u_y;                 ///< m v_x / F, m v_y / F (0 where F == 0).
  V2 q_cmd;                   ///< (phi_d, theta_d) from the inversion, before the filter [rad].
  V2 q_f, q_f_dot, q_f_ddot;  ///< Command-filter values, rates and accelerations.
  V3 q_d, q_d_dot, q_d_ddot;  ///< What the inner loop tracks (see attitude_derivatives).
  V3 e, e_dot;                ///< q_d - q and its rate.
  V3 s;                       ///< Sliding variables e' + c e.
  V3 sw_a;                    ///< sw(s), inner loop.
  V3 C;                       ///< C(q') of (2) at the measured rates.
  V3 tau;                     ///< Torque [N m].
};

/// Evaluates the law of rbsmc.md at measured (p, p', q, q'), reference r and filter state z.
template <typename T>
RbSmcTerms<T> ComputeRbSmcTerms(const RbSmcGains& k,
                                const model::Airframe& airframe,
                                const Eigen::Matrix<T, 3, 1>& p,
                                const Eigen::Matrix<T, 3, 1>& p_dot,
                                const Eigen::Matrix<T, 3, 1>& q,
                                const Eigen::Matrix<T, 3, 1>& q_dot,
                                const scenario::ReferenceSampleT<T>& r,
                                const Eigen::Matrix<T, 4, 1>& z) {
  using std::asin;
  using std::atan2;
  using std::cos;
  using std::sin;
  using std::sqrt;
  using V3 = Eigen::Matrix<T, 3, 1>;
  const RbSmcOptions& opt = k.options;
  const auto clamp_unit = [](const T& x) {
    return x > T(1.0) ? T(1.0) : (x < T(-1.0) ? T(-1.0) : x);
  };
  RbSmcTerms<T> o;
  // Outer loop: z1 = j_r - j, z2 = j' - j_r' - l1 z1.
  const V3 l1 = k.l1.cast<T>(), l2 = k.l2.cast<T>(), eta = k.eta.cast<T>();
  o.z1 = r.p - p;
  o.z2 = p_dot - r.v - l1.cwiseProduct(o.z1);
  for (int j = 0; j < 3; ++j) o.sw_p[j] = RbSmcSwitch<T>(opt.switching, o.z2[j], k.delta_p);
  // v = j_r'' - l1 (z2 + l1 z1) + z1 - l2 z2 - eta sw(z2).
  o.v = r.a - l1.cwiseProduct(o.z2 + l1.cwiseProduct(o.z1)) + o.z1 - l2.cwiseProduct(o.z2) -
        eta.cwiseProduct(o.sw_p);
  // Thrust and desired attitude.
  const T c_psir = cos(r.psi), s_psir = sin(r.psi);
  const T vzg = o.v[2] + airframe.g;
  if (opt.thrust_inversion == RbSmcThrustInversion::kAttitudeCoupled) {
    // F = m (v_z + g) / (c_phi c_theta), with the measured attitude.
    o.F = airframe.m * vzg / (cos(q[0]) * cos(q[1]));
  } else {
    // F = m |[v_x, v_y, v_z + g]|.
    o.F = airframe.m * sqrt(o.v[0] * o.v[0] + o.v[1] * o.v[1] + vzg * vzg);
  }
  // u = m v / F (0 where F == 0: no thrust, no direction).
  o.u_x = o.F == T(0.0) ? T(0.0) : airframe.m * o.v[0] / o.F;
  o.u_y = o.F == T(0.0) ? T(0.0) : airframe.m * o.v[1] / o.F;
  // phi_d = asin(u_x s_psir - u_y c_psir) (both inversions).
  o.q_cmd[0] = asin(clamp_unit(o.u_x * s_psir - o.u_y * c_psir));
  if (opt.thrust_inversion == RbSmcThrustInversion::kAttitudeCoupled) {
    // theta_d = asin((u_x c_psir + u_y s_psir) / c_phi_d).
    o.q_cmd[1] = asin(clamp_unit((o.u_x * c_psir + o.u_y * s_psir) / cos(o.q_cmd[0])));
  } else {
    // theta_d = atan2(v_x c_psir + v_y s_psir, v_z + g).
    o.q_cmd[1] = atan2(o.v[0] * c_psir + o.v[1] * s_psir, vzg);
  }
  // Command filter: qf'' = omega_n^2 (q_cmd - qf) - 2 zeta omega_n qf'.
  o.q_f = z.template segment<2>(0);
  o.q_f_dot = z.template segment<2>(2);
  o.q_f_ddot =
      T(k.omega_n * k.omega_n) * (o.q_cmd - o.q_f) - T(2.0 * k.zeta * k.omega_n) * o.q_f_dot;
  if (opt.attitude_derivatives == RbSmcAttitudeDerivatives::kFilter) {
    o.q_d = V3(o.q_f[0], o.q_f[1], r.psi);
    o.q_d_dot = V3(o.q_f_dot[0], o.q_f_dot[1], r.psi_dot);
    o.q_d_ddot = V3(o.q_f_ddot[0], o.q_f_ddot[1], r.psi_ddot);
  } else {
    o.q_d = V3(o.q_cmd[0], o.q_cmd[1], r.psi);
    o.q_d_dot = V3(T(0.0), T(0.0), r.psi_dot);
    o.q_d_ddot = V3(T(0.0), T(0.0), r.psi_ddot);
  }
  // Inner loop: e = q_d - q, s = e' + c e.
  const V3 c = k.c.cast<T>();
  o.e = o.q_d - q;
  o.e_dot = o.q_d_dot - q_dot;
  o.s = o.e_dot + c.cwiseProduct(o.e);
  for (int i = 0; i < 3; ++i) o.sw_a[i] = RbSmcSwitch<T>(opt.switching, o.s[i], k.delta_a);
  // tau = J (q_d'' + c e' + eps sw(s) + k s) - C(q').
  o.C = model::Gyroscopic<T>(airframe.J, q_dot);
  const V3 J = airframe.J.cast<T>();
  o.tau = J.cwiseProduct(o.q_d_ddot + c.cwiseProduct(o.e_dot) +
                         k.eps.cast<T>().cwiseProduct(o.sw_a) + k.k.cast<T>().cwiseProduct(o.s)) -
          o.C;
  return o;
}

class RbSmcController final : public Controller {
 public:
  static constexpr int kStateSize = 4;
  /// `airframe` is the controller's model (m, J, g); the plant may differ.
  RbSmcController(const RbSmcGains& gains, const model::Airframe& airframe)
      : gains_(gains), airframe_(airframe) {}

  [[nodiscard]] std::string_view name() const override { return "rb_smc"; }
  [[nodiscard]] int state_size() const override { return kStateSize; }
  /// Filter on its input and at rest: [phi_f, theta_f] = (phi_d, theta_d) at (t, y, r), rates 0.
  [[nodiscard]] ControllerState InitialState(double t,
                                             const model::RigidState& y,
                                             const scenario::ReferenceSample& r) const override;
  /// z' = [phi_f', theta_f', phi_f'', theta_f''] (whatever the options); signals as above.
  using Controller::Evaluate;
  /// (The law takes cos of the measured angles in one thrust option only; `trig` is unused.)
  void Evaluate(double t,
                const model::RigidState& y,
                const model::AngleTrig& trig,
                const scenario::ReferenceSample& r,
                const ControllerState& z,
                ControlOutput* u,
                ControllerState* z_dot,
                ControlSignals* signals) const override;

  /// All terms of the law at a point (double).
  [[nodiscard]] RbSmcTerms<double> Terms(const model::RigidState& y,
                                         const scenario::ReferenceSample& r,
                                         const ControllerState& z) const;

  [[nodiscard]] const RbSmcGains& gains() const { return gains_; }
  [[nodiscard]] const model::Airframe& airframe() const { return airframe_; }

 private:
  RbSmcGains gains_;
  model::Airframe airframe_;
};

}  // namespace quadtune::control
