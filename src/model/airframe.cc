#include "model/airframe.h"

#include <cmath>

namespace quadtune::model {

std::vector<ValidationError> Airframe::Validate(const std::string& prefix) const {
  std::vector<ValidationError> errors;
  auto positive = [&](const char* name, double v) {
    if (!(std::isfinite(v) && v > 0.0)) {
      errors.push_back({.key_path = prefix + name,
                        .message = "expected a finite number > 0, got " + std::to_string(v)});
    }
  };
  positive("mass", m);
  for (int i = 0; i < 3; ++i) {
    if (!(std::isfinite(J[i]) && J[i] > 0.0)) {
      errors.push_back({.key_path = prefix + "inertia[" + std::to_string(i) + "]",
                        .message = "expected a finite number > 0, got " + std::to_string(J[i])});
    }
  }
  positive("gravity", g);
  positive("arm_length", l);
  positive("lift_coefficient", b);
  positive("drag_coefficient", c);
  positive("rotor_speed_max", w_max);
  if (errors.empty() && MaxThrust() <= HoverThrust()) {
    errors.push_back({.key_path = prefix + "rotor_speed_max",
                      .message = "4 b w_max^2 = " + std::to_string(MaxThrust()) +
                                 " N cannot lift m g = " + std::to_string(HoverThrust()) +
                                 " N: the rotor limit is below hover"});
  }
  return errors;
}

}  // namespace quadtune::model
