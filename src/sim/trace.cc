#include "sim/trace.h"

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "model/mixer.h"

namespace quadtune::sim {

std::vector<std::string> TraceColumns() { return TraceColumns(model::Airframe{}); }

std::vector<std::string> TraceColumns(const model::Airframe& airframe) {
  std::vector<std::string> cols = {"t_s",          "x_m",          "y_m",          "z_m",          "vx_mps",
          "vy_mps",       "vz_mps",       "phi_rad",      "theta_rad",    "psi_rad",
          "phi_dot_radps", "theta_dot_radps", "psi_dot_radps", "F_N",     "tau1_Nm",
          "tau2_Nm",      "tau3_Nm",      "dhat1",        "dhat2",        "dhat3",
          "tauhat1",      "tauhat2",      "tauhat3",      "ex_m",         "ey_m",
          "ez_m",         "xr_m",         "yr_m",         "zr_m",         "psi_r_rad",
          "phi_d_rad",    "theta_d_rad",  "psi_d_rad",    "d1",           "d2",
          "d3",           "tau_d1",       "tau_d2",       "tau_d3",       "dtilde1",
          "dtilde2",      "dtilde3",      "tautilde1",    "tautilde2",    "tautilde3",
  };
  const int n = static_cast<int>(airframe.Rotors().size());
  for (int i = 1; i <= n; ++i) cols.push_back("w" + std::to_string(i) + "_sq");
  cols.push_back("rotor_saturated");
  if (!airframe.actuation.ideal()) {
    // What the rotors realised (docs/actuation.md).
    for (const char* c : {"F_real_N", "tau1_real_Nm", "tau2_real_Nm", "tau3_real_Nm"}) cols.push_back(c);
    for (int i = 1; i <= n; ++i) cols.push_back("w" + std::to_string(i) + "_sq_flown");
    cols.push_back("allocation_limited");
  }
  return cols;
}

void WriteTraceCsv(const std::vector<Sample>& samples, const model::Airframe& airframe,
                   std::ostream& out) {
  const auto cols = TraceColumns(airframe);
  // The "+" mixer without an idle speed keeps its closed form (3) (the paper's bytes); other
  // airframes use their allocator, whose limits include w_min.
  std::optional<model::Allocator> alloc;
  if (airframe.layout != model::RotorLayout::kQuadPlus || airframe.w_min != 0.0) {
    alloc.emplace(airframe.Rotors());
  }
  const bool realised = !airframe.actuation.ideal();
  const int n_rotors = static_cast<int>(airframe.Rotors().size());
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
    if (!alloc) {
      const model::RotorCommand rc = model::MixInverse(airframe, s.u.F, s.u.tau);
      for (int i = 0; i < 4; ++i) put(rc.w_squared[i]);
      put(rc.saturated() ? 1.0 : 0.0);
    } else {
      const model::RotorVector w2 =
          alloc->Unconstrained(Eigen::Vector4d(s.u.F, s.u.tau[0], s.u.tau[1], s.u.tau[2]));
      for (int i = 0; i < w2.size(); ++i) put(w2[i]);
      const bool out_of_range = (w2.array() < alloc->lower().array()).any() ||
                                (w2.array() > alloc->upper().array()).any();
      put(out_of_range ? 1.0 : 0.0);
    }
    if (realised) {
      put(s.realised.F);
      for (int i = 0; i < 3; ++i) put(s.realised.tau[i]);
      for (int i = 0; i < n_rotors; ++i) put(i < s.rotor_w2.size() ? s.rotor_w2[i] : std::nan(""));
      put(s.allocation_limited ? 1.0 : 0.0);
    }
    out << "\n";
  }
}

}  // namespace quadtune::sim
