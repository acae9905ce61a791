#include "sim/trace.h"

#include <cmath>
#include <cstdio>

#include "model/mixer.h"

namespace quadtune::sim {

std::vector<std::string> TraceColumns() {
  return {"t_s",          "x_m",          "y_m",          "z_m",          "vx_mps",
          "vy_mps",       "vz_mps",       "phi_rad",      "theta_rad",    "psi_rad",
          "phi_dot_radps", "theta_dot_radps", "psi_dot_radps", "F_N",     "tau1_Nm",
          "tau2_Nm",      "tau3_Nm",      "dhat1",        "dhat2",        "dhat3",
          "tauhat1",      "tauhat2",      "tauhat3",      "ex_m",         "ey_m",
          "ez_m",         "xr_m",         "yr_m",         "zr_m",         "psi_r_rad",
          "phi_d_rad",    "theta_d_rad",  "psi_d_rad",    "d1",           "d2",
          "d3",           "tau_d1",       "tau_d2",       "tau_d3",       "dtilde1",
          "dtilde2",      "dtilde3",      "tautilde1",    "tautilde2",    "tautilde3",
          "w1_sq",        "w2_sq",        "w3_sq",        "w4_sq",        "rotor_saturated"};
}

void WriteTraceCsv(const std::vector<Sample>& samples, const model::Airframe& airframe,
                   std::ostream& out) {
  const auto cols = TraceColumns();
  for (std::size_t i = 0; i < cols.size(); ++i) out << (i ? "," : "") << cols[i];
  out << "\n";
  char buf[64];
  auto put = [&](double v, bool first = false) {
    std::snprintf(buf, sizeof buf, "%.9g", v);
    if (!first) out << ',';
    out << buf;
  };
  for (const Sample& s : samples) {
    put(s.t, true);
    for (const auto* v : {&s.x.p, &s.x.p_dot, &s.x.q, &s.x.q_dot})
      for (int i = 0; i < 3; ++i) put((*v)[i]);
    put(s.u.F);
    for (int i = 0; i < 3; ++i) put(s.u.tau[i]);
    for (int i = 0; i < 3; ++i) put(s.s.d_hat[i]);
    for (int i = 0; i < 3; ++i) put(s.s.tau_hat[i]);
    for (int i = 0; i < 3; ++i) put(s.x.p[i] - s.r.p[i]);
    for (int i = 0; i < 3; ++i) put(s.r.p[i]);
    put(s.r.psi);
    for (int i = 0; i < 3; ++i) put(s.s.q_d[i]);
    for (int i = 0; i < 3; ++i) put(s.d[i]);
    for (int i = 0; i < 3; ++i) put(s.tau_d[i]);
    for (int i = 0; i < 3; ++i) put(s.d[i] - s.s.d_hat[i]);
    for (int i = 0; i < 3; ++i) put(s.tau_d[i] - s.s.tau_hat[i]);
    const model::RotorCommand rc = model::MixInverse(airframe, s.u.F, s.u.tau);
    for (int i = 0; i < 4; ++i) put(rc.w_squared[i]);
    put(rc.saturated() ? 1.0 : 0.0);
    out << "\n";
  }
}

}  // namespace quadtune::sim
