#include "certify/bounds.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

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

/// Fastest angular rate of any non-constant sinusoid of a signal.
double FastestOmega(const scenario::SinusoidSignal& s) {
  double w = 0.0;
  for (const auto& t : s.terms) {
    if (t.amplitude != 0.0) w = std::max(w, t.omega);
  }
  return w;
}

/// Lower bound of sup_t ||d'(t)||: the largest sample; infinite for a jump.
void SampleDerivative(const scenario::Disturbance& d, const std::vector<double>& times,
                      const std::string& name, BoundValue* b) {
  double best = 0.0, at = 0.0;
  if (d.HasJump()) {
    best = std::numeric_limits<double>::infinity();
    for (const auto& st : d.steps) {
      if (st.rise_time == 0.0 && !st.value.isZero()) {
        at = st.time;
        break;
      }
    }
  } else {
    std::vector<double> ts = times;
    for (const auto& st : d.steps) {
      if (st.rise_time > 0.0) ts.push_back(st.time + st.rise_time / 2.0);
    }
    for (const double t : ts) {
      const double v = d.Derivative(t).norm();
      if (v > best) {
        best = v;
        at = t;
      }
    }
  }
  if (b->sampled_scenario.empty() || best > b->sampled_value) {
    b->sampled_value = best;
    b->sampled_scenario = name;
    b->sampled_time = at;
  }
}

/// Lower bound of Reference::Bounds().mu1(): the sum over n = 0..3 of the sampled sups of
/// ||p_r^(n)(t)|| and |psi_r^(n)(t)|.
void SampleMu1(const scenario::Reference& r, const std::vector<double>& times,
               const std::string& name, BoundValue* b) {
  std::array<double, 4> p{}, psi{};
  for (const double t : times) {
    double x[4], y[4], z[4], w[4];
    r.position()[0].Derivatives(t, x);
    r.position()[1].Derivatives(t, y);
    r.position()[2].Derivatives(t, z);
    r.yaw().Derivatives(t, w);
    for (int n = 0; n < 4; ++n) {
      p[n] = std::max(p[n], std::sqrt(x[n] * x[n] + y[n] * y[n] + z[n] * z[n]));
      psi[n] = std::max(psi[n], std::abs(w[n]));
    }
  }
  double v = 0.0;
  for (int n = 0; n < 4; ++n) v += p[n] + psi[n];
  if (b->sampled_scenario.empty() || v > b->sampled_value) {
    b->sampled_value = v;
    b->sampled_scenario = name;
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

  // Lower bounds by sampling (bounds.h): one grid for every scenario.
  double w_max = 0.0;
  for (const auto& s : scenarios) {
    for (int i = 0; i < 3; ++i) {
      w_max = std::max({w_max, FastestOmega(s.reference.position()[i]),
                        FastestOmega(s.d.axes[i]), FastestOmega(s.tau_d.axes[i])});
    }
    w_max = std::max(w_max, FastestOmega(s.reference.yaw()));
  }
  const double wanted = w_max * b.t_ref * kSamplesPerPeriod / (2.0 * std::numbers::pi);
  const int n = static_cast<int>(std::clamp(std::ceil(wanted), 1000.0,
                                            static_cast<double>(kMaxBoundSamples)));
  std::vector<double> times(static_cast<std::size_t>(n) + 1);
  for (int k = 0; k <= n; ++k) times[static_cast<std::size_t>(k)] = b.t_ref * k / n;
  for (const auto& s : scenarios) {
    SampleDerivative(s.d, times, s.name, &b.delta_d);
    SampleDerivative(s.tau_d, times, s.name, &b.delta_tau);
    SampleMu1(s.reference, times, s.name, &b.mu_1);
  }
  Resolve(options.delta_d, &b.delta_d);
  Resolve(options.delta_tau, &b.delta_tau);
  Resolve(options.mu_1, &b.mu_1);
  return b;
}

}  // namespace quadtune::certify
