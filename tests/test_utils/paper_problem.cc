#include "test_utils/paper_problem.h"

#include <cmath>
#include <numbers>

namespace quadtune::testing {

model::Airframe PaperAirframe() {
  model::Airframe a;
  a.m = 4.34;
  a.J = {0.082, 0.0845, 0.1377};
  a.g = 9.8;
  a.l = 0.315;
  a.b = 5e-5;
  a.c = 4.002e-8;
  a.w_max = 900.0;
  return a;
}

scenario::Scenario PaperScenario() {
  const double pi = std::numbers::pi, k = 1.0 / std::sqrt(3.0);
  scenario::Scenario s;
  s.name = "nominal";
  s.reference = scenario::Reference::HaPark2022();
  s.d.axes[0].offset = 2.5;
  s.d.axes[1].offset = 1.25;
  s.d.axes[2].offset = 2.0;
  s.tau_d.axes[0].terms.push_back({k / 0.082, 8.0 * pi, 0.0});
  s.tau_d.axes[1].terms.push_back({k / 0.0845, pi, 0.0});
  s.tau_d.axes[2].terms.push_back({k / 0.1377, 4.0 * pi, pi / 2.0});
  s.initial.p = {0.0, -3.0, 1.0};
  return s;
}

}  // namespace quadtune::testing
