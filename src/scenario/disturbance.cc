#include "scenario/disturbance.h"

#include <algorithm>
#include <cmath>

#include "common/trig.h"

namespace quadtune::scenario {

Eigen::Vector3d Disturbance::Value(double t) const {
  Eigen::Vector3d d;
  for (int i = 0; i < 3; ++i) {
    const SinusoidSignal& s = axes[i];
    double v = s.offset;
    for (const auto& term : s.terms) v += term.amplitude * SinCos(term.omega * t + term.phase).s;
    d[i] = v;
  }
  for (const auto& step : steps) {
    double fraction;
    if (step.rise_time > 0.0) {
      fraction = std::clamp((t - step.time) / step.rise_time, 0.0, 1.0);
    } else {
      fraction = t >= step.time ? 1.0 : 0.0;
    }
    d += fraction * step.value;
  }
  return d;
}

Eigen::Vector3d Disturbance::Derivative(double t) const {
  Eigen::Vector3d d;
  for (int i = 0; i < 3; ++i) {
    double v = 0.0;
    for (const auto& term : axes[i].terms) {
      v += term.amplitude * term.omega * SinCos(term.omega * t + term.phase).c;
    }
    d[i] = v;
  }
  for (const auto& step : steps) {
    if (step.rise_time > 0.0 && t >= step.time && t < step.time + step.rise_time) {
      d += step.value / step.rise_time;
    }
  }
  return d;
}

bool Disturbance::HasJump() const {
  return std::any_of(steps.begin(), steps.end(), [](const StepTerm& s) {
    return s.rise_time == 0.0 && !s.value.isZero();
  });
}

Eigen::Vector3d Disturbance::DerivativeBoundPerAxis() const {
  Eigen::Vector3d bound;
  for (int i = 0; i < 3; ++i) bound[i] = axes[i].DerivativeBound(1);
  for (const auto& step : steps) {
    for (int i = 0; i < 3; ++i) {
      if (step.value[i] == 0.0) continue;
      bound[i] += step.rise_time > 0.0 ? std::abs(step.value[i]) / step.rise_time
                                       : std::numeric_limits<double>::infinity();
    }
  }
  return bound;
}

bool Disturbance::IsZero() const {
  for (const auto& s : axes) {
    if (s.offset != 0.0) return false;
    for (const auto& term : s.terms)
      if (term.amplitude != 0.0) return false;
  }
  for (const auto& step : steps)
    if (!step.value.isZero()) return false;
  return true;
}

}  // namespace quadtune::scenario
