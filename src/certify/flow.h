// The closed loop of Theorem 1 written on error coordinates, as templates on the scalar type so
// that one text serves double (set-sampled evidence, tests), forward-mode duals (alpha' along
// the flow, the steepest directions of set-sampled evidence) and affine forms (interval
// evidence, certify/enclosure.h):
//   RegionPointT   one point of the certified region: error coordinates (packed as
//                  ErrorCoordinates::Packed), e_p, reference values, disturbance values;
//   ErrorDynamicsAt  the 23-number state with those coordinates and its rate x', in a form whose
//                  algebra cancels (the coordinates are used as given, never recomputed);
//   RatesAtT       alpha_1', alpha_2', Psi, Y at the point: (15) and (22) on Dual<T, 1>, every
//                  input seeded with its rate from the error dynamics.
// The position p_r does not enter (the plant and the law depend on p - p_r only), so p_r = 0.
#pragma once

#include <Eigen/Core>
#include <array>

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
  scenario::ReferenceSampleT<T> r{};          ///< r.p unused (0); v, a, j; psi and its derivatives.
  Vec3T<T> d = Vec3T<T>::Constant(T(0.0));    ///< d [m/s^2].
  Vec3T<T> tau_d = Vec3T<T>::Constant(T(0.0));  ///< tau_d [rad/s^2].
};

/// zeta = eps_1 and alpha_12 of (15) from e_1, e_p', dhat, cos/sin psi and p_r'':
///   f_1 of (12), eps_1 = -k13 e_13 - f_13 - dhat_3,
///   alpha_12 = (-k11 e_11 - f_11 - dhat_1 c_psi - dhat_2 s_psi) / zeta.
template <typename T>
void ZetaAlpha12(const control::DobDscGains& k,
                 const model::Airframe& airframe,
                 const Vec3T<T>& e1,
                 const Vec3T<T>& e_p_dot,
                 const Vec3T<T>& d_hat,
                 const T& cp,
                 const T& sp,
                 const Vec3T<T>& a_r,
                 T* f12,
                 T* zeta,
                 T* alpha12) {
  const T ax = k.Gamma_p[0] * e_p_dot[0] - a_r[0];
  const T ay = k.Gamma_p[1] * e_p_dot[1] - a_r[1];
  const T f11 = cp * ax + sp * ay;
  *f12 = sp * ax - cp * ay;
  const T f13 = -airframe.g - a_r[2] + k.Gamma_p[2] * e_p_dot[2];
  *zeta = -k.K1[2] * e1[2] - f13 - d_hat[2];
  *alpha12 = (-k.K1[0] * e1[0] - f11 - d_hat[0] * cp - d_hat[1] * sp) / *zeta;
}

/// alpha_11 of (15): (-k12 e_12 - f_12 - dhat_1 s_psi + dhat_2 c_psi) / (zeta Sq_theta).
template <typename T>
T Alpha11(const control::DobDscGains& k,
          const Vec3T<T>& e1,
          const Vec3T<T>& d_hat,
          const T& cp,
          const T& sp,
          const T& f12,
          const T& zeta,
          const T& Sq_theta) {
  return (-k.K1[1] * e1[1] - f12 - d_hat[0] * sp + d_hat[1] * cp) / (zeta * Sq_theta);
}

/// alpha_2 of (22) with alphabar_1' = -Gamma_1^-1 w_1 (11):
///   Y^-1 (-K_2 e_2 - [Gamma_1^-1 w_1; -psi_r'] - [e_12 zeta Sq_theta; e_11 zeta; 0]).
template <typename T>
Vec3T<T> Alpha2(const control::DobDscGains& k,
                const Vec3T<T>& e1,
                const Vec3T<T>& e2,
                const T& w11,
                const T& w12,
                const T& zeta,
                const T& Sq_theta,
                const Vec3T<T>& Y,
                const T& psi_r_dot) {
  return Vec3T<T>((-k.K2[0] * e2[0] - w11 / k.Gamma1[0] - e1[1] * zeta * Sq_theta) / Y[0],
                  (-k.K2[1] * e2[1] - w12 / k.Gamma1[1] - e1[0] * zeta) / Y[1],
                  -k.K2[2] * e2[2] + psi_r_dot);
}

/// The state with the coordinates of a region point, and its rate: the closed loop written in
/// error coordinates.
template <typename T>
struct ErrorDynamicsT {
  LoopStateT<T> x;      ///< p, p', q, q', alphabar_1, alphabar_2, rho_1, rho_2.
  LoopStateT<T> x_dot;  ///< x' of the ideal loop (the plant is the controller's model).
  T eps1;               ///< eps_1 of (15) (= zeta where it is not 0).
  T phibar, thetabar, Sq_theta, f12;
  Vec3T<T> Y, Phi_e1, e_p_dot, d_hat;
  T cp, sp;  ///< cos psi, sin psi.
};

/// The state whose error coordinates are those of `pt` (undoing (8)-(11), (15), (16), (22),
/// (28)), and x' there, computed from the coordinates themselves wherever the law would
/// recompute them from the state: e_1, e_2, e_3, w_1, w_2, dtilde, tautilde are taken as given,
/// and only alpha_1, alpha_2, zeta, phibar, thetabar and the trigonometry are formed. The same
/// equations as control::ComputeDobDscTerms and the plant (1)-(2), in a form whose algebra
/// cancels exactly (tests/certify/interval_test.cc checks both against the simulated loop):
///   psi = e_23 + psi_r;  p = e_p (p_r = 0);  e_p' = Phi(psi) e_1 - Gamma_p e_p;  p' = p_r' + e_p'
///   dhat = d - dtilde;  eps_1 = -k13 e_13 - f_13 - dhat_3 (15), zeta = eps_1
///   thetabar = e_22 + alpha_12 + w_12;  phibar = e_21 + alpha_11 + w_11 (alpha_11 reads
///   thetabar);  Sq = sqrt(1 + bar^2);  cos(atan bar) = 1/Sq, sin(atan bar) = bar/Sq
///   alphabar_1 = alpha_1 + w_1;  alphabar_1' = -Gamma_1^-1 w_1 (11)
///   alpha_2 = Y^-1 (-K_2 e_2 - [Gamma_1^-1 w_1; -psi_r'] - [e_12 zeta Sq_theta; e_11 zeta; 0])
///   alphabar_2 = alpha_2 + w_2;  alphabar_2' = -Gamma_2^-1 w_2;  q' = e_3 + alphabar_2
///   p'' = R(q) F/m + d - G = zeta [c_psi thetabar + s_psi phibar Sq_theta,
///                                  s_psi thetabar - c_psi phibar Sq_theta, 1] + d - G  (1), (15)
///   q'' = J^-1 (C + tau) + tau_d = -K_3 e_3 + tautilde + alphabar_2' - Y e_2        (2), (27)
///   rho_1 = dhat - L_1 p';  rho_1' = L_1 (G - R F/m - dhat) + Phi e_1                (16)
///   rho_2 = tauhat - L_2 q';  rho_2' = -L_2 (-K_3 e_3 + alphabar_2' - Y e_2) + e_3   (28)
template <typename T>
ErrorDynamicsT<T> ErrorDynamicsAt(const control::DobDscGains& k,
                                  const model::Airframe& airframe,
                                  const RegionPointT<T>& pt) {
  using std::atan;
  using std::cos;
  using std::sin;
  using std::sqrt;
  const auto& c = pt.c;
  const auto& r = pt.r;
  const Vec3T<T> e1(c[0], c[1], c[2]), e2(c[3], c[4], c[5]), e3(c[6], c[7], c[8]);
  const T w11 = c[9], w12 = c[10];
  const Vec3T<T> w2(c[11], c[12], c[13]), d_tilde(c[14], c[15], c[16]),
      tau_tilde(c[17], c[18], c[19]);
  const T psi = e2[2] + r.psi;
  const T cp = cos(psi), sp = sin(psi);
  const Vec3T<T> Phi_e1(cp * e1[0] + sp * e1[1], sp * e1[0] - cp * e1[1], e1[2]);  // (8)
  const Vec3T<T> e_p_dot = Phi_e1 - k.Gamma_p.cast<T>().cwiseProduct(pt.e_p);
  const Vec3T<T> p_dot = r.v + e_p_dot;
  const Vec3T<T> d_hat = pt.d - d_tilde;
  const Vec3T<T> tau_hat = pt.tau_d - tau_tilde;
  ErrorDynamicsT<T> out;
  T f12, zeta, alpha12;
  ZetaAlpha12<T>(k, airframe, e1, e_p_dot, d_hat, cp, sp, r.a, &f12, &zeta, &alpha12);
  out.eps1 = zeta;  // the caller refuses points where eps1 may be 0
  const T thetabar = e2[1] + alpha12 + w12;
  const T Sq_theta = sqrt(T(1.0) + thetabar * thetabar);
  const T alpha11 = Alpha11<T>(k, e1, d_hat, cp, sp, f12, zeta, Sq_theta);
  const T phibar = e2[0] + alpha11 + w11;
  // (11), (22)
  const T ab1_dot0 = -w11 / k.Gamma1[0], ab1_dot1 = -w12 / k.Gamma1[1];
  const Vec3T<T> Y(T(1.0) + phibar * phibar, T(1.0) + thetabar * thetabar, T(1.0));
  const Vec3T<T> alpha2 = Alpha2<T>(k, e1, e2, w11, w12, zeta, Sq_theta, Y, r.psi_dot);
  out.phibar = phibar;
  out.thetabar = thetabar;
  out.Sq_theta = Sq_theta;
  out.f12 = f12;
  out.Y = Y;
  out.Phi_e1 = Phi_e1;
  out.e_p_dot = e_p_dot;
  out.d_hat = d_hat;
  out.cp = cp;
  out.sp = sp;
  const Vec3T<T> alphabar2 = alpha2 + w2;
  const Vec3T<T> ab2_dot(-w2[0] / k.Gamma2[0], -w2[1] / k.Gamma2[1], -w2[2] / k.Gamma2[2]);
  const Vec3T<T> q_dot = e3 + alphabar2;
  // Accelerations: R(q) F/m = zeta [..] and J^-1 (C + tau) = -K_3 e_3 - tauhat + alphabar_2' - Y
  // e_2.
  const Vec3T<T> RF_m(zeta * (cp * thetabar + sp * phibar * Sq_theta),
                      zeta * (sp * thetabar - cp * phibar * Sq_theta),
                      zeta);
  const Vec3T<T> G(T(0.0), T(0.0), T(airframe.g));
  const Vec3T<T> ang = -k.K3.cast<T>().cwiseProduct(e3) + ab2_dot - Y.cwiseProduct(e2);
  LoopStateT<T>& x = out.x;
  x.template segment<3>(0) = pt.e_p;
  x.template segment<3>(3) = p_dot;
  x[6] = atan(phibar);
  x[7] = atan(thetabar);
  x[8] = psi;
  x.template segment<3>(9) = q_dot;
  x[12] = alpha11 + w11;
  x[13] = alpha12 + w12;
  x.template segment<3>(14) = alphabar2;
  x.template segment<3>(17) = d_hat - k.L1.cast<T>().cwiseProduct(p_dot);
  x.template segment<3>(20) = tau_hat - k.L2.cast<T>().cwiseProduct(q_dot);
  LoopStateT<T>& f = out.x_dot;
  f.template segment<3>(0) = p_dot;
  f.template segment<3>(3) = RF_m + pt.d - G;
  f.template segment<3>(6) = q_dot;
  f.template segment<3>(9) = ang + tau_tilde;
  f[12] = ab1_dot0;
  f[13] = ab1_dot1;
  f.template segment<3>(14) = ab2_dot;
  f.template segment<3>(17) = k.L1.cast<T>().cwiseProduct(G - RF_m - d_hat) + Phi_e1;
  f.template segment<3>(20) = -k.L2.cast<T>().cwiseProduct(ang) + e3;
  return out;
}

/// alpha_1', alpha_2' and the state-dependent factors of Theorem 1 at one point.
template <typename T>
struct RatesT {
  Eigen::Matrix<T, 2, 1> alpha1_dot;  ///< [1/s]
  Vec3T<T> alpha2_dot;                ///< [rad/s^2]
  T psi;                              ///< zeta^2 (1 + thetabar^2).
  T y_phi, y_theta;                   ///< sec^2 phi = 1 + phibar^2, sec^2 theta.
  T eps1;                             ///< zeta where eps1 != 0 (15).
  // The rates of the error coordinates that the derivation forms on the way (the quadratic
  // certificate's z', ErrorRatesAtT below):
  Vec3T<T> e_p_dot;  ///< e_p' = Phi e_1 - Gamma_p e_p.
  Vec3T<T> e1_dot;   ///< e_1'.
  Vec3T<T> e2_dot;   ///< e_2' (the Gamma_1^-1 w_1 terms cancelled).
  Vec3T<T> Phi_e1;   ///< Phi(psi) e_1.
  Vec3T<T> Y;        ///< [sec^2 phi, sec^2 theta, 1].
};

/// alpha_1' and alpha_2' along the flow by forward mode (Dual<T, 1>) through ZetaAlpha12,
/// Alpha11 and Alpha2, with every input seeded by its rate from the error dynamics:
///   e_p'' = p'' - p_r'';  psi' = q'_3;  dhat' = L_1 dtilde + Phi e_1 ((16) with (1));
///   e_1' = d/dt [Phi(psi) (e_p' + Gamma_p e_p)] (8);  phibar' = Y_1 q'_1, thetabar' = Y_2 q'_2;
///   w_1' = -Gamma_1^-1 w_1 - alpha_1' (11);
///   e_2' = [Y_1 (e_31 + w_21) - k21 e_21 - e_12 zeta Sq_theta,
///           Y_2 (e_32 + w_22) - k22 e_22 - e_11 zeta, e_33 - k23 e_23 + w_23]   ((9), (22))
/// (the Gamma_1^-1 w_1 terms of q' and alphabar_1' cancel in e_2' and are left out, so that an
/// enclosure does not have to cancel them). Same values as the law differentiated at the state
/// (tests/certify/interval_test.cc).
template <typename T>
RatesT<T> RatesAtT(const control::DobDscGains& k,
                   const model::Airframe& airframe,
                   const RegionPointT<T>& pt) {
  using F = Dual<T, 1>;
  using V3F = Vec3T<F>;
  const ErrorDynamicsT<T> s = ErrorDynamicsAt<T>(k, airframe, pt);
  auto seed = [](const T& value, const T& rate) {
    F f = F::Of(value);
    f.v[0] = rate;
    return f;
  };
  const auto& c = pt.c;
  const Vec3T<T> e1(c[0], c[1], c[2]), e2(c[3], c[4], c[5]), e3(c[6], c[7], c[8]);
  const Vec3T<T> w2(c[11], c[12], c[13]), d_tilde(c[14], c[15], c[16]);
  const T w11 = c[9], w12 = c[10];
  const T zeta0 = s.eps1, cp = s.cp, sp = s.sp;
  // psi' = q'_3 = e_33 + w_23 + alpha_23, alpha_23 = -k23 e_23 + psi_r' (22).
  const T psi_rate = e3[2] + w2[2] - k.K2[2] * e2[2] + pt.r.psi_dot;
  // Y_1 q'_1 and Y_2 q'_2 with Y alpha_2 = numerator of (22) written out (no Y * (n / Y)).
  const T phibar_rate =
      s.Y[0] * (e3[0] + w2[0]) - k.K2[0] * e2[0] - w11 / k.Gamma1[0] - e1[1] * zeta0 * s.Sq_theta;
  const T thetabar_rate =
      s.Y[1] * (e3[1] + w2[1]) - k.K2[1] * e2[1] - w12 / k.Gamma1[1] - e1[0] * zeta0;
  // Phi dtilde.
  const T Pd0 = cp * d_tilde[0] + sp * d_tilde[1], Pd1 = sp * d_tilde[0] - cp * d_tilde[1];
  // e_1' = psi' [-e_12, e_11, 0] + [zeta (e_22 + w_12) - k11 e_11 + (Phi dtilde)_1,
  //        zeta Sq_theta (e_21 + w_11) - k12 e_12 + (Phi dtilde)_2, -k13 e_13 + dtilde_3]:
  // (8) differentiated with (1), (15) (Phi^2 = I, Phi R(q) F/m = zeta [thetabar, phibar
  // Sq_theta, 1], zeta alpha_12 and zeta Sq_theta alpha_11 are the numerators of (15)).
  const Vec3T<T> e1_rate(
      -psi_rate * e1[1] + zeta0 * (e2[1] + w12) - k.K1[0] * e1[0] + Pd0,
      psi_rate * e1[0] + zeta0 * s.Sq_theta * (e2[0] + w11) - k.K1[1] * e1[1] + Pd1,
      -k.K1[2] * e1[2] + d_tilde[2]);
  // e_p'' = Phi' e_1 + Phi e_1' - Gamma_p e_p',  Phi' = psi' [[-s, c, 0], [c, s, 0], [0, 0, 0]].
  const Vec3T<T> e_p_ddot(psi_rate * (-sp * e1[0] + cp * e1[1]) + cp * e1_rate[0] +
                              sp * e1_rate[1] - k.Gamma_p[0] * s.e_p_dot[0],
                          psi_rate * (cp * e1[0] + sp * e1[1]) + sp * e1_rate[0] - cp * e1_rate[1] -
                              k.Gamma_p[1] * s.e_p_dot[1],
                          e1_rate[2] - k.Gamma_p[2] * s.e_p_dot[2]);
  // e_2' (the Gamma_1^-1 w_1 terms of Y q' and alphabar_1' cancel).
  const T e2_rates[3] = {s.Y[0] * (e3[0] + w2[0]) - k.K2[0] * e2[0] - e1[1] * zeta0 * s.Sq_theta,
                         s.Y[1] * (e3[1] + w2[1]) - k.K2[1] * e2[1] - e1[0] * zeta0,
                         e3[2] - k.K2[2] * e2[2] + w2[2]};
  // Inputs with their rates.
  const F Psi = seed(s.x[8], psi_rate);
  using std::cos;
  using std::sin;
  const F Cp = cos(Psi), Sp = sin(Psi);
  V3F E_p_dot, D_hat, A_r, E1, E2;
  for (int i = 0; i < 3; ++i) {
    E_p_dot[i] = seed(s.e_p_dot[i], e_p_ddot[i]);
    D_hat[i] = seed(s.d_hat[i], k.L1[i] * d_tilde[i] + s.Phi_e1[i]);
    A_r[i] = seed(pt.r.a[i], pt.r.j[i]);
    E1[i] = seed(e1[i], e1_rate[i]);
    E2[i] = seed(e2[i], e2_rates[i]);
  }
  F f12, zeta, alpha12;
  ZetaAlpha12<F>(k, airframe, E1, E_p_dot, D_hat, Cp, Sp, A_r, &f12, &zeta, &alpha12);
  const F Thetabar = seed(s.thetabar, thetabar_rate);
  const F Phibar = seed(s.phibar, phibar_rate);
  using std::sqrt;
  const F Sq_theta = sqrt(F(1.0) + Thetabar * Thetabar);
  const F alpha11 = Alpha11<F>(k, E1, D_hat, Cp, Sp, f12, zeta, Sq_theta);
  const F W11 = seed(c[9], -c[9] / k.Gamma1[0] - alpha11.v[0]);
  const F W12 = seed(c[10], -c[10] / k.Gamma1[1] - alpha12.v[0]);
  const V3F Y(F(1.0) + Phibar * Phibar, F(1.0) + Thetabar * Thetabar, F(1.0));
  const V3F alpha2 =
      Alpha2<F>(k, E1, E2, W11, W12, zeta, Sq_theta, Y, seed(pt.r.psi_dot, pt.r.psi_ddot));
  RatesT<T> out;
  out.alpha1_dot[0] = alpha11.v[0];
  out.alpha1_dot[1] = alpha12.v[0];
  for (int i = 0; i < 3; ++i) out.alpha2_dot[i] = alpha2[i].v[0];
  out.psi = s.eps1 * s.eps1 * (T(1.0) + s.thetabar * s.thetabar);
  out.y_phi = s.Y[0];
  out.y_theta = s.Y[1];
  out.eps1 = s.eps1;
  out.e_p_dot = s.e_p_dot;
  out.e1_dot = e1_rate;
  out.e2_dot = Vec3T<T>(e2_rates[0], e2_rates[1], e2_rates[2]);
  out.Phi_e1 = s.Phi_e1;
  out.Y = s.Y;
  return out;
}

/// The 23 error states of the quadratic certificate, z = (e_p, e_1, e_2, e_3, w_1, w_2, dtilde,
/// tautilde): e_p first, then the 20 coordinates of Theorem 1 in Packed order.
inline constexpr int kErrorStates = 23;
template <typename T>
using ErrorStateT = Eigen::Matrix<T, kErrorStates, 1>;

/// z' of the closed loop in error coordinates, the vector field f(z, w) of the quadratic
/// certificate (docs/quadratic-certificate.md, (Q1)); w is the exogenous point (reference
/// derivatives and disturbance values in `pt`, disturbance rates d', tau_d' here):
///   e_p' = Phi e_1 - Gamma_p e_p                                  (8)
///   e_1', e_2'  as in RatesAtT                                      (8), (9), (15), (22)
///   e_3' = q'' - alphabar_2' = -K_3 e_3 - Y e_2 + tautilde         (27)
///   w_1' = -Gamma_1^-1 w_1 - alpha_1'                              (11)
///   w_2' = -Gamma_2^-1 w_2 - alpha_2'                              (11)
///   dtilde' = d' - dhat' = d' - L_1 dtilde - Phi e_1               (16)
///   tautilde' = tau_d' - tauhat' = tau_d' - L_2 tautilde - e_3     (28)
/// (dhat' = rho_1' + L_1 p'' = L_1 (d - dhat) + Phi e_1 with (1); tauhat' = rho_2' + L_2 q'' =
/// L_2 tautilde + e_3 with (2).) Same values as the simulated loop's coordinates differentiated
/// along its flow (tests/certify/quadratic_test.cc).
template <typename T>
ErrorStateT<T> ErrorRatesAtT(const control::DobDscGains& k,
                             const model::Airframe& airframe,
                             const RegionPointT<T>& pt,
                             const Vec3T<T>& d_dot,
                             const Vec3T<T>& tau_d_dot,
                             T* eps1 = nullptr) {
  const RatesT<T> q = RatesAtT<T>(k, airframe, pt);
  if (eps1 != nullptr) *eps1 = q.eps1;
  const auto& c = pt.c;
  ErrorStateT<T> z_dot;
  for (int i = 0; i < 3; ++i) {
    const T e2 = c[static_cast<std::size_t>(3 + i)], e3 = c[static_cast<std::size_t>(6 + i)];
    const T w2 = c[static_cast<std::size_t>(11 + i)];
    const T d_tilde = c[static_cast<std::size_t>(14 + i)];
    const T tau_tilde = c[static_cast<std::size_t>(17 + i)];
    z_dot[i] = q.e_p_dot[i];
    z_dot[3 + i] = q.e1_dot[i];
    z_dot[6 + i] = q.e2_dot[i];
    z_dot[9 + i] = -k.K3[i] * e3 - q.Y[i] * e2 + tau_tilde;                    // (27)
    z_dot[14 + i] = -w2 / k.Gamma2[i] - q.alpha2_dot[i];                         // (11)
    z_dot[17 + i] = d_dot[i] - k.L1[i] * d_tilde - q.Phi_e1[i];                  // (16)
    z_dot[20 + i] = tau_d_dot[i] - k.L2[i] * tau_tilde - e3;                     // (28)
  }
  z_dot[12] = -c[9] / k.Gamma1[0] - q.alpha1_dot[0];  // (11)
  z_dot[13] = -c[10] / k.Gamma1[1] - q.alpha1_dot[1];
  return z_dot;
}

}  // namespace quadtune::certify
