#include "certify/lyapunov.h"

#include <cmath>

namespace quadtune::certify {

ErrorVector ErrorCoordinates::Packed() const {
  ErrorVector v;
  v << e1, e2, e3, w1, w2, d_tilde, tau_tilde;
  return v;
}

ErrorCoordinates ErrorCoordinates::Unpack(const ErrorVector& v, const Eigen::Vector3d& e_p) {
  ErrorCoordinates c;
  c.e1 = v.segment<3>(0);
  c.e2 = v.segment<3>(3);
  c.e3 = v.segment<3>(6);
  c.w1 = v.segment<2>(9);
  c.w2 = v.segment<3>(11);
  c.d_tilde = v.segment<3>(14);
  c.tau_tilde = v.segment<3>(17);
  c.e_p = e_p;
  return c;
}

control::DobDscTerms<double> TermsAt(const control::DobDscGains& gains,
                                     const model::Airframe& airframe, const LoopState& x,
                                     const scenario::ReferenceSample& r) {
  const Eigen::Matrix<double, 11, 1> z = x.segment<11>(sim::kPlantStates);
  return control::ComputeDobDscTerms<double>(gains, airframe, x.segment<3>(0), x.segment<3>(3),
                                             x.segment<3>(6), x.segment<3>(9), r, z);
}

double LyapunovVT(const control::DobDscTerms<double>& o, const Eigen::Vector3d& d,
                  const Eigen::Vector3d& tau_d) {
  return (o.e_1.squaredNorm() + (d - o.d_hat).squaredNorm() + o.e_2.squaredNorm() +
          o.e_3.squaredNorm() + (tau_d - o.tau_hat).squaredNorm() + o.w1.squaredNorm() +
          o.w2.squaredNorm()) /
         2.0;
}

ErrorCoordinates ErrorsOf(const control::DobDscGains& gains, const model::Airframe& airframe,
                          const LoopState& x, const scenario::ReferenceSample& r,
                          const Eigen::Vector3d& d, const Eigen::Vector3d& tau_d) {
  const control::DobDscTerms<double> o = TermsAt(gains, airframe, x, r);
  ErrorCoordinates c;
  c.e1 = o.e_1;
  c.e2 = o.e_2;
  c.e3 = o.e_3;
  c.w1 = o.w1;
  c.w2 = o.w2;
  c.d_tilde = d - o.d_hat;
  c.tau_tilde = tau_d - o.tau_hat;
  c.e_p = o.e_p;
  return c;
}

bool StateFromErrors(const control::DobDscGains& k, const model::Airframe& airframe,
                     const ErrorCoordinates& c, const scenario::ReferenceSample& r,
                     const Eigen::Vector3d& d, const Eigen::Vector3d& tau_d, LoopState* x) {
  const double psi = c.e2[2] + r.psi;
  const double cp = std::cos(psi), sp = std::sin(psi);
  const Eigen::Vector3d p = r.p + c.e_p;
  const Eigen::Vector3d Phi_e1(cp * c.e1[0] + sp * c.e1[1], sp * c.e1[0] - cp * c.e1[1], c.e1[2]);
  const Eigen::Vector3d e_p_dot = Phi_e1 - k.Gamma_p.cwiseProduct(c.e_p);
  const Eigen::Vector3d p_dot = r.v + e_p_dot;
  const Eigen::Vector3d d_hat = d - c.d_tilde;
  const Eigen::Vector3d rho1 = d_hat - k.L1.cwiseProduct(p_dot);
  // (12), (15) as in ComputeDobDscTerms.
  const double ax = k.Gamma_p[0] * e_p_dot[0] - r.a[0];
  const double ay = k.Gamma_p[1] * e_p_dot[1] - r.a[1];
  const double f11 = cp * ax + sp * ay, f12 = sp * ax - cp * ay;
  const double f13 = -airframe.g - r.a[2] + k.Gamma_p[2] * e_p_dot[2];
  const double eps1 = -k.K1[2] * c.e1[2] - f13 - d_hat[2];
  const double zeta = eps1 == 0.0 ? k.eps2 : eps1;
  if (!(std::isfinite(zeta)) || eps1 == 0.0) return false;
  const double alpha12 = (-k.K1[0] * c.e1[0] - f11 - d_hat[0] * cp - d_hat[1] * sp) / zeta;
  const double thetabar = c.e2[1] + alpha12 + c.w1[1];
  const double Sq_theta = std::sqrt(1.0 + thetabar * thetabar);
  const double alpha11 =
      (-k.K1[1] * c.e1[1] - f12 - d_hat[0] * sp + d_hat[1] * cp) / (zeta * Sq_theta);
  const double phibar = c.e2[0] + alpha11 + c.w1[0];
  const Eigen::Vector2d alphabar1 = Eigen::Vector2d(alpha11, alpha12) + c.w1;
  const Eigen::Vector3d q(std::atan(phibar), std::atan(thetabar), psi);
  // alpha_2 (22) does not depend on q', alphabar_2 or rho_2: evaluate the law with them at 0.
  LoopState y = LoopState::Zero(sim::kPlantStates + 11);
  y.segment<3>(0) = p;
  y.segment<3>(3) = p_dot;
  y.segment<3>(6) = q;
  y.segment<2>(12) = alphabar1;
  y.segment<3>(17) = rho1;
  const control::DobDscTerms<double> o = TermsAt(k, airframe, y, r);
  const Eigen::Vector3d alphabar2 = o.alpha2 + c.w2;
  const Eigen::Vector3d q_dot = c.e3 + alphabar2;
  const Eigen::Vector3d tau_hat = tau_d - c.tau_tilde;
  y.segment<3>(9) = q_dot;
  y.segment<3>(14) = alphabar2;
  y.segment<3>(20) = tau_hat - k.L2.cwiseProduct(q_dot);
  if (!y.allFinite()) return false;
  *x = y;
  return true;
}

}  // namespace quadtune::certify
