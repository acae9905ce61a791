#include "report/step_response.h"

#include <algorithm>
#include <cmath>

namespace quadtune::report {

namespace {

/// The time at which y, linear between samples i-1 and i, crosses `level` (y[i-1] < level <= y[i]).
double Crossing(const std::vector<double>& t, const std::vector<double>& y, std::size_t i, double level) {
  const double dy = y[i] - y[i - 1];
  if (!(dy > 0.0)) return t[i];
  return t[i - 1] + (level - y[i - 1]) / dy * (t[i] - t[i - 1]);
}

}  // namespace

std::optional<StepResponse> MeasureStep(const std::vector<double>& t, const std::vector<double>& e,
                                        double min_step, double band) {
  const std::size_t n = std::min(t.size(), e.size());
  if (n < 2 || !std::isfinite(e[0]) || !(std::abs(e[0]) > min_step)) return std::nullopt;
  StepResponse r;
  r.step = e[0];
  std::vector<double> y(n);
  for (std::size_t i = 0; i < n; ++i) y[i] = 1.0 - e[i] / e[0];
  r.final_error = e[n - 1];

  std::optional<double> t10, t90;
  for (std::size_t i = 1; i < n && !t90; ++i) {
    if (!t10 && y[i] >= 0.1) t10 = y[0] >= 0.1 ? t[0] : Crossing(t, y, i, 0.1);
    if (y[i] >= 0.9) t90 = Crossing(t, y, i, 0.9);
  }
  if (t10 && t90) r.rise_time = *t90 - *t10;

  double peak = -INFINITY;
  for (double v : y) {
    if (std::isfinite(v)) peak = std::max(peak, v);
  }
  r.overshoot = std::max(0.0, peak - 1.0);

  // Settling: the last sample outside the band; the response settles where the segment after
  // it enters the band.
  const auto outside = [&](std::size_t i) { return !std::isfinite(y[i]) || std::abs(1.0 - y[i]) > band; };
  if (outside(n - 1)) return r;
  std::size_t last_out = n;  // none
  for (std::size_t i = n; i-- > 0;) {
    if (outside(i)) {
      last_out = i;
      break;
    }
  }
  if (last_out == n) {
    r.settling_time = t[0];
    return r;
  }
  const std::size_t i = last_out + 1;  // inside the band from here on
  const double d0 = std::abs(1.0 - y[last_out]), d1 = std::abs(1.0 - y[i]);
  const double frac = std::isfinite(d0) && d0 > d1 ? (d0 - band) / (d0 - d1) : 1.0;
  r.settling_time = t[last_out] + std::clamp(frac, 0.0, 1.0) * (t[i] - t[last_out]);
  return r;
}

}  // namespace quadtune::report
