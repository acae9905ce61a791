#include "certify/bounds.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace quadtune::certify {

namespace {

/// Upper bound of sup_t s(t) for s = offset + sum A sin(...) + ramps.
double SupValue(const scenario::Disturbance& d, int axis) {
  double v = d.axes[axis].offset;
  for (const auto& t : d.axes[axis].terms) v += std::abs(t.amplitude);
  for (const auto& s : d.steps) v += std::max(0.0, s.value[axis]);
  return v;
}

/// Longest period of any non-constant sinusoid of a signal.
double LongestPeriod(const scenario::SinusoidSignal& s) {
  double T = 0.0;
  for (const auto& t : s.terms) {
    if (t.omega > 0.0 && t.amplitude != 0.0) T = std::max(T, 2.0 * std::numbers::pi / t.omega);
  }
  return T;
}

void Take(double v, const std::string& name, BoundValue* b) {
  if (b->scenario.empty() || v > b->formula_value) {
    b->formula_value = v;
    b->scenario = name;
  }
}

void Resolve(const std::optional<double>& declared, BoundValue* b) {
  if (declared) {
    b->value = *declared;
    b->evidence = "declared";
  } else {
    b->value = b->formula_value;
    b->evidence = "formula";
  }
}

}  // namespace

ClassBounds ComputeClassBounds(const model::Airframe& airframe,
                               const std::vector<scenario::Scenario>& scenarios,
                               const CertifyOptions& options,
                               const sim::SimulationOptions& simulation) {
  ClassBounds b;
  b.zeta_ref_min = std::numeric_limits<double>::infinity();
  double T = 0.0;
  for (const auto& s : scenarios) {
    Take(s.d.DerivativeBound(), s.name, &b.delta_d);
    Take(s.tau_d.DerivativeBound(), s.name, &b.delta_tau);
    Take(s.reference.Bounds().mu1(), s.name, &b.mu_1);
    const double z_acc = s.reference.position()[2].DerivativeBound(2);
    b.zeta_ref_min = std::min(b.zeta_ref_min, airframe.g - z_acc - SupValue(s.d, 2));
    const Eigen::Vector3d e0 = (s.initial.p - s.reference.Sample(0.0).p).cwiseAbs();
    b.e_p0_abs = b.e_p0_abs.cwiseMax(e0);
    for (int i = 0; i < 3; ++i) {
      T = std::max({T, LongestPeriod(s.reference.position()[i]), LongestPeriod(s.d.axes[i]),
                    LongestPeriod(s.tau_d.axes[i])});
    }
    T = std::max(T, LongestPeriod(s.reference.yaw()));
    for (const auto& st : s.d.steps) T = std::max(T, st.time + st.rise_time);
    for (const auto& st : s.tau_d.steps) T = std::max(T, st.time + st.rise_time);
  }
  if (scenarios.empty()) b.zeta_ref_min = airframe.g;
  // Cover one full period of the slowest term (capped) and at least the simulated horizon.
  b.t_ref = std::max(simulation.duration, std::min(T, 1e4));
  Resolve(options.delta_d, &b.delta_d);
  Resolve(options.delta_tau, &b.delta_tau);
  Resolve(options.mu_1, &b.mu_1);
  return b;
}

}  // namespace quadtune::certify
