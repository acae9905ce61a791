// The closed loop of Theorem 1 written on error coordinates, as templates on the scalar type so
// that one text serves double (set-sampled evidence, tests), forward-mode duals (alpha' along
// the flow) and intervals (interval evidence, certify/enclosure.h):
//   RegionPointT   one point of the certified region: error coordinates (packed as
//                  ErrorCoordinates::Packed), e_p, reference values, disturbance values;
//   StateFromErrorsT  the 23-number state with those coordinates (undoes (8)-(11), (15), (16),
//                  (22), (28); certify/lyapunov.h says how);
//   FlowT          x' = f(x) of the paper's plant (1)-(2) with the controller's own model and the
//                  law (8)-(28): the ideal closed loop the theorem is about;
//   RatesAtT       alpha_1', alpha_2', zeta, thetabar, Y at the point: the law evaluated on
//                  Dual<T, 1> seeded with (x, x') and the reference with its derivatives.
// The position p_r does not enter (the plant and the law depend on p - p_r only), so p_r = 0.
#pragma once

#include <array>

#include <Eigen/Core>

#include "certify/dual.h"
#include "control/dob_dsc_controller.h"
#include "model/airframe.h"
#include "scenario/reference.h"

namespace quadtune::certify {

inline constexpr int kLoopStates = 23;
inline constexpr int kPointErrorDims = 20;

template <typename T>
using Vec3T = Eigen::Matrix<T, 3, 1>;
template <typename T>
using LoopStateT = Eigen::Matrix<T, kLoopStates, 1>;

template <typename T>
struct RegionPointT {
  std::array<T, kPointErrorDims> c{};  ///< e1, e2, e3, w1, w2, dtilde, tautilde (Packed order).
  Vec3T<T> e_p = Vec3T<T>::Constant(T(0.0));  ///< p - p_r [m].
  scenario::ReferenceSampleT<T> r{};  ///< r.p unused (0); v, a, j; psi and its derivatives.
  Vec3T<T> d = Vec3T<T>::Constant(T(0.0));      ///< d [m/s^2].
  Vec3T<T> tau_d = Vec3T<T>::Constant(T(0.0));  ///< tau_d [rad/s^2].
};

/// What StateFromErrorsT found: eps1 of (15) at the point (zeta = eps1 there; where it may be
/// 0 the desired tilt is undefined and the caller must not trust the state).
template <typename T>
struct StateAtT {
  LoopStateT<T> x;
  T eps1;
};

/// psi = e_23 + psi_r; p = e_p (p_r = 0); p' = p_r' + Phi e_1 - Gamma_p e_p; dhat = d - dtilde;
/// thetabar = e_22 + alpha_12 + w_12; phibar = e_21 + alpha_11 + w_11 (alpha_12 does not depend
/// on thetabar, alpha_11 does); alphabar_1 = alpha_1 + w_1; alphabar_2 = alpha_2 + w_2 (alpha_2
/// does not depend on q', alphabar_2, rho_2); q' = e_3 + alphabar_2; rho_1 = dhat - L_1 p'
/// (16); rho_2 = tauhat - L_2 q' (28), tauhat = tau_d - tautilde.
template <typename T>
StateAtT<T> StateFromErrorsT(const control::DobDscGains& k, const model::Airframe& airframe,
                             const RegionPointT<T>& pt) {
  using std::atan;
  using std::cos;
  using std::sin;
  using std::sqrt;
  const auto& c = pt.c;
  const auto& r = pt.r;
  const T psi = c[5] + r.psi;
  const T cp = cos(psi), sp = sin(psi);
  const Vec3T<T> e1(c[0], c[1], c[2]);
  const Vec3T<T> Phi_e1(cp * e1[0] + sp * e1[1], sp * e1[0] - cp * e1[1], e1[2]);  // (8)
  const Vec3T<T> e_p_dot = Phi_e1 - k.Gamma_p.cast<T>().cwiseProduct(pt.e_p);
  const Vec3T<T> p_dot = r.v + e_p_dot;
  const Vec3T<T> d_hat = pt.d - Vec3T<T>(c[14], c[15], c[16]);
  const Vec3T<T> rho1 = d_hat - k.L1.cast<T>().cwiseProduct(p_dot);
  // (12), (15) as in ComputeDobDscTerms.
  const T ax = k.Gamma_p[0] * e_p_dot[0] - r.a[0];
  const T ay = k.Gamma_p[1] * e_p_dot[1] - r.a[1];
  const T f11 = cp * ax + sp * ay, f12 = sp * ax - cp * ay;
  const T f13 = -airframe.g - r.a[2] + k.Gamma_p[2] * e_p_dot[2];
  StateAtT<T> out;
  out.eps1 = -k.K1[2] * e1[2] - f13 - d_hat[2];
  const T zeta = out.eps1;  // the caller refuses points where eps1 may be 0
  const T alpha12 = (-k.K1[0] * e1[0] - f11 - d_hat[0] * cp - d_hat[1] * sp) / zeta;
  const T thetabar = c[4] + alpha12 + c[10];
  const T Sq_theta = sqrt(T(1.0) + thetabar * thetabar);
  const T alpha11 = (-k.K1[1] * e1[1] - f12 - d_hat[0] * sp + d_hat[1] * cp) / (zeta * Sq_theta);
  const T phibar = c[3] + alpha11 + c[9];
  LoopStateT<T> y = LoopStateT<T>::Constant(T(0.0));
  y.template segment<3>(0) = pt.e_p;
  y.template segment<3>(3) = p_dot;
  y[6] = atan(phibar);
  y[7] = atan(thetabar);
  y[8] = psi;
  y[12] = alpha11 + c[9];
  y[13] = alpha12 + c[10];
  y.template segment<3>(17) = rho1;
  // alpha_2 (22) with q', alphabar_2 and rho_2 still 0 (it does not read them).
  const control::DobDscTerms<T> o = control::ComputeDobDscTerms<T>(
      k, airframe, Vec3T<T>(y.template segment<3>(0)), Vec3T<T>(y.template segment<3>(3)),
      Vec3T<T>(y.template segment<3>(6)), Vec3T<T>(y.template segment<3>(9)), r,
      Eigen::Matrix<T, 11, 1>(y.template segment<11>(12)));
  const Vec3T<T> alphabar2 = o.alpha2 + Vec3T<T>(c[11], c[12], c[13]);
  const Vec3T<T> q_dot = Vec3T<T>(c[6], c[7], c[8]) + alphabar2;
  const Vec3T<T> tau_hat = pt.tau_d - Vec3T<T>(c[17], c[18], c[19]);
  y.template segment<3>(9) = q_dot;
  y.template segment<3>(14) = alphabar2;
  y.template segment<3>(20) = tau_hat - k.L2.cast<T>().cwiseProduct(q_dot);
  out.x = y;
  return out;
}

/// The law's terms at a state (no noise).
template <typename T>
control::DobDscTerms<T> TermsAtT(const control::DobDscGains& k, const model::Airframe& airframe,
                                 const LoopStateT<T>& x, const scenario::ReferenceSampleT<T>& r) {
  return control::ComputeDobDscTerms<T>(
      k, airframe, Vec3T<T>(x.template segment<3>(0)), Vec3T<T>(x.template segment<3>(3)),
      Vec3T<T>(x.template segment<3>(6)), Vec3T<T>(x.template segment<3>(9)), r,
      Eigen::Matrix<T, 11, 1>(x.template segment<11>(12)));
}

/// x' of the ideal loop: p'' = R(q) F/m + d - G (1), q'' = J^-1 C(q') + J^-1 tau + tau_d (2),
/// controller states from (11), (16), (28); the plant is the controller's model `airframe`.
template <typename T>
LoopStateT<T> FlowT(const control::DobDscGains& k, const model::Airframe& airframe,
                    const LoopStateT<T>& x, const scenario::ReferenceSampleT<T>& r,
                    const Vec3T<T>& d, const Vec3T<T>& tau_d) {
  const control::DobDscTerms<T> o = TermsAtT<T>(k, airframe, x, r);
  using std::cos;
  using std::sin;
  const T c_phi = cos(x[6]), s_phi = sin(x[6]), c_theta = cos(x[7]), s_theta = sin(x[7]);
  const T c_psi = cos(x[8]), s_psi = sin(x[8]);
  const Vec3T<T> R(c_psi * s_theta * c_phi + s_psi * s_phi, s_psi * s_theta * c_phi - c_psi * s_phi,
                   c_theta * c_phi);  // model::ThrustDirection
  LoopStateT<T> f;
  f.template segment<3>(0) = x.template segment<3>(3);
  f.template segment<3>(3) = R * (o.F / airframe.m) + d - Vec3T<T>(T(0.0), T(0.0), T(airframe.g));
  const Vec3T<T> q_dot = x.template segment<3>(9);
  f.template segment<3>(6) = q_dot;
  f.template segment<3>(9) =
      (model::Gyroscopic<T>(airframe.J, q_dot) + o.tau).cwiseQuotient(airframe.J.cast<T>()) + tau_d;
  f.template segment<2>(12) = o.alphabar1_dot;
  f.template segment<3>(14) = o.alphabar2_dot;
  f.template segment<3>(17) = o.rho1_dot;
  f.template segment<3>(20) = o.rho2_dot;
  return f;
}

/// alpha_1', alpha_2' and the state-dependent factors of Theorem 1 at one point.
template <typename T>
struct RatesT {
  Eigen::Matrix<T, 2, 1> alpha1_dot;  ///< [1/s]
  Vec3T<T> alpha2_dot;                ///< [rad/s^2]
  T psi;                              ///< zeta^2 (1 + thetabar^2).
  T y_phi, y_theta;                   ///< sec^2 phi = 1 + phibar^2, sec^2 theta.
  T eps1;                             ///< zeta where eps1 != 0 (15).
};

/// alpha' = d alpha/dx x' + d alpha/dt: the law on Dual<T, 1> seeded with (x, x') and
/// (p_r^(n), p_r^(n+1)); p_r'''' is not needed (the law reads p_r, p_r', p_r'' only).
template <typename T>
RatesT<T> RatesAtT(const control::DobDscGains& k, const model::Airframe& airframe,
                   const RegionPointT<T>& pt) {
  using F = Dual<T, 1>;
  const StateAtT<T> s = StateFromErrorsT<T>(k, airframe, pt);
  const LoopStateT<T> x_dot = FlowT<T>(k, airframe, s.x, pt.r, pt.d, pt.tau_d);
  auto seed = [](const T& value, const T& rate) {
    F f = F::Of(value);
    f.v[0] = rate;
    return f;
  };
  LoopStateT<F> X;
  for (int i = 0; i < kLoopStates; ++i) X[i] = seed(s.x[i], x_dot[i]);
  scenario::ReferenceSampleT<F> r;
  for (int i = 0; i < 3; ++i) {
    r.p[i] = seed(T(0.0), pt.r.v[i]);
    r.v[i] = seed(pt.r.v[i], pt.r.a[i]);
    r.a[i] = seed(pt.r.a[i], pt.r.j[i]);
    r.j[i] = seed(pt.r.j[i], T(0.0));
  }
  r.psi = seed(pt.r.psi, pt.r.psi_dot);
  r.psi_dot = seed(pt.r.psi_dot, pt.r.psi_ddot);
  r.psi_ddot = seed(pt.r.psi_ddot, pt.r.psi_dddot);
  r.psi_dddot = seed(pt.r.psi_dddot, T(0.0));
  const control::DobDscTerms<F> o = TermsAtT<F>(k, airframe, X, r);
  RatesT<T> out;
  for (int i = 0; i < 2; ++i) out.alpha1_dot[i] = o.alpha1[i].v[0];
  for (int i = 0; i < 3; ++i) out.alpha2_dot[i] = o.alpha2[i].v[0];
  out.psi = o.zeta.a * o.zeta.a * (T(1.0) + o.thetabar.a * o.thetabar.a);
  out.y_phi = o.Y[0].a;
  out.y_theta = o.Y[1].a;
  out.eps1 = s.eps1;
  return out;
}

}  // namespace quadtune::certify
