#include "certify/region.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "certify/interval.h"
#include "certify/suprema.h"

namespace quadtune::certify {

namespace {

/// Range of the n-th derivative of a sinusoid sum over all t, outward-rounded.
ValueRange SignalRange(const scenario::SinusoidSignal& s, int n) {
  Interval sum(0.0);
  for (const auto& term : s.terms) {
    Interval w_n(1.0);
    for (int i = 0; i < n; ++i) w_n = w_n * Interval(term.omega);
    sum = sum + Interval(std::abs(term.amplitude)) * w_n;
  }
  const Interval centre(n == 0 ? s.offset : 0.0);
  const Interval lo = centre - sum, hi = centre + sum;
  return {lo.lo, hi.hi};
}

/// Range of one axis of a disturbance value over all t.
ValueRange DisturbanceRange(const scenario::Disturbance& d, int axis) {
  ValueRange r = SignalRange(d.axes[static_cast<std::size_t>(axis)], 0);
  for (const auto& step : d.steps) {  // value * clamp(...) in [min(0, v), max(0, v)]
    const double v = step.value[axis];
    r.lo = RoundDown(r.lo + std::min(0.0, v));
    r.hi = RoundUp(r.hi + std::max(0.0, v));
  }
  return r;
}

ValueRange HullOf(const ValueRange& a, const ValueRange& b) {
  return {std::min(a.lo, b.lo), std::max(a.hi, b.hi)};
}

std::string Fmt(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

}  // namespace

const std::array<std::string, kExoDims>& ExoNames() {
  static const std::array<std::string, kExoDims> names = {"v_x",
                                                          "v_y",
                                                          "v_z",
                                                          "a_x",
                                                          "a_y",
                                                          "a_z",
                                                          "j_x",
                                                          "j_y",
                                                          "j_z",
                                                          "psi",
                                                          "psi_dot",
                                                          "psi_ddot",
                                                          "psi_dddot",
                                                          "d_x",
                                                          "d_y",
                                                          "d_z",
                                                          "tau_d_x",
                                                          "tau_d_y",
                                                          "tau_d_z"};
  return names;
}

ScenarioSpan SpanOf(const control::DobDscGains& gains,
                    const model::Airframe& airframe,
                    const scenario::Scenario& s) {
  ScenarioSpan span;
  span.name = s.name;
  for (int i = 0; i < 3; ++i) {
    const auto& axis = s.reference.position()[static_cast<std::size_t>(i)];
    span.exo[static_cast<std::size_t>(i)] = SignalRange(axis, 1);
    span.exo[static_cast<std::size_t>(3 + i)] = SignalRange(axis, 2);
    span.exo[static_cast<std::size_t>(6 + i)] = SignalRange(axis, 3);
    span.exo[static_cast<std::size_t>(13 + i)] = DisturbanceRange(s.d, i);
    span.exo[static_cast<std::size_t>(16 + i)] = DisturbanceRange(s.tau_d, i);
  }
  for (int n = 0; n < 4; ++n) {
    span.exo[static_cast<std::size_t>(9 + n)] = SignalRange(s.reference.yaw(), n);
  }
  const scenario::ReferenceSample r0 = s.reference.Sample(0.0);
  span.e_p0_abs = (s.initial.p - r0.p).cwiseAbs();
  span.V_T0 = InitialVT(gains, airframe, s);
  span.mass_scale = s.mass_scale;
  span.other_plant_scales = s.HasRotorOrInertiaScales();
  return span;
}

CertifiedRegion RegionOf(const control::DobDscGains& gains,
                         const model::Airframe& airframe,
                         const std::vector<scenario::Scenario>& scenarios,
                         double mu_2) {
  CertifiedRegion region;
  region.mu_2 = mu_2;
  // Rounded up: the e_p box must contain the invariant one.
  const double r = RoundUp(std::sqrt(RoundUp(2.0 * mu_2)));
  Eigen::Vector3d e0 = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < scenarios.size(); ++k) {
    ScenarioSpan span = SpanOf(gains, airframe, scenarios[k]);
    e0 = e0.cwiseMax(span.e_p0_abs);
    for (int i = 0; i < kExoDims; ++i) {
      const auto u = static_cast<std::size_t>(i);
      region.exo[u] = k == 0 ? span.exo[u] : HullOf(region.exo[u], span.exo[u]);
    }
    region.scenarios.push_back(std::move(span));
  }
  for (int i = 0; i < 3; ++i) {
    region.e_p_box[i] = std::max(e0[i], RoundUp(r / gains.Gamma_p[i]));
  }
  return region;
}

std::array<ValueRange, 6> DisturbanceRateRanges(const std::vector<scenario::Scenario>& scenarios) {
  std::array<ValueRange, 6> out{};
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < scenarios.size(); ++k) {
    const scenario::Disturbance* dist[2] = {&scenarios[k].d, &scenarios[k].tau_d};
    for (int which = 0; which < 2; ++which) {
      for (int i = 0; i < 3; ++i) {
        ValueRange r = SignalRange(dist[which]->axes[static_cast<std::size_t>(i)], 1);
        for (const auto& step : dist[which]->steps) {
          const double v = step.value[i];
          if (v == 0.0) continue;
          if (!(step.rise_time > 0.0)) {
            r.lo = v < 0.0 ? -kInf : r.lo;
            r.hi = v > 0.0 ? kInf : r.hi;
            continue;
          }
          const Interval slope = Interval(v) / Interval(step.rise_time);
          r.lo = RoundDown(r.lo + std::min(0.0, slope.lo));
          r.hi = RoundUp(r.hi + std::max(0.0, slope.hi));
        }
        auto& o = out[static_cast<std::size_t>(3 * which + i)];
        o = k == 0 ? r : HullOf(o, r);
      }
    }
  }
  return out;
}

std::vector<std::string> CertifiedRegion::Outside() const {
  std::vector<std::string> out;
  const auto& names = ExoNames();
  for (const ScenarioSpan& s : scenarios) {
    for (int i = 0; i < kExoDims; ++i) {
      const auto u = static_cast<std::size_t>(i);
      if (!exo[u].Contains(s.exo[u])) {
        out.push_back("scenario " + s.name + ": " + names[u] +
                      Fmt(" spans [%.9g, %.9g], outside the region's [%.9g, ",
                          s.exo[u].lo,
                          s.exo[u].hi,
                          exo[u].lo) +
                      Fmt("%.9g]", exo[u].hi));
      }
    }
    for (int i = 0; i < 3; ++i) {
      if (!(s.e_p0_abs[i] <= e_p_box[i])) {
        out.push_back("scenario " + s.name +
                      Fmt(": |e_p(0)| on axis %.0f is %.9g m, above the "
                          "region's box %.9g m",
                          i,
                          s.e_p0_abs[i],
                          e_p_box[i]));
      }
    }
    if (!(s.V_T0 <= mu_2)) {
      out.push_back("scenario " + s.name +
                    Fmt(": V_T(0) = %.9g is above the level mu_2 = %.9g", s.V_T0, mu_2));
    }
    if (s.other_plant_scales) {
      out.push_back("scenario " + s.name +
                    ": its plant's inertia, lift, drag or rotor speed differs from the model's; "
                    "the region holds the paper's plant with the controller's own model only");
    }
    if (s.mass_scale != 1.0) {
      out.push_back("scenario " + s.name +
                    Fmt(": its plant mass is %.6g x the model's; the region holds the paper's "
                        "plant with the controller's own model only",
                        s.mass_scale));
    }
  }
  return out;
}

std::string CertifiedRegion::Describe() const {
  std::string s = Fmt("every initial state with V_T(0) <= mu_2 = %.6g and |e_p,i(0)| <= "
                      "(%.6g, %.6g, ",
                      mu_2,
                      e_p_box[0],
                      e_p_box[1]) +
                  Fmt("%.6g) m; every reference whose derivatives lie in", e_p_box[2]);
  const auto& names = ExoNames();
  std::string ref, dist;
  for (int i = 0; i < kExoDims; ++i) {
    const auto u = static_cast<std::size_t>(i);
    std::string& into = i < 13 ? ref : dist;
    into += " " + names[u] +
            (exo[u].Degenerate() ? Fmt(" = %.6g", exo[u].lo)
                                 : Fmt(" in [%.6g, %.6g]", exo[u].lo, exo[u].hi));
    into += ",";
  }
  s += ref + " and every disturbance whose values lie in" + dist;
  s += " with rates within delta_d and delta_tau; the paper's plant with the controller's model";
  return s;
}

}  // namespace quadtune::certify
