#include "model/airframe.h"

#include <cmath>

namespace quadtune::model {

std::string_view ToString(ActuationModel model) {
  return model == ActuationModel::kIdeal ? "ideal" : "rotors";
}

std::vector<Rotor> Airframe::Rotors() const {
  if (layout == RotorLayout::kCustom) return custom_rotors;
  Rotor each;
  each.b = b;
  each.c = c;
  each.w_min = w_min;
  each.w_max = w_max;
  each.time_constant = motor_time_constant;
  return PresetRotors(layout, l, each);
}

double Airframe::MaxThrust() const {
  if (layout != RotorLayout::kCustom) {
    const double n = layout == RotorLayout::kHexaX ? 6.0 : layout == RotorLayout::kOctaX ? 8.0 : 4.0;
    return n * b * w_max * w_max;
  }
  double sum = 0.0;
  for (const Rotor& r : custom_rotors) sum += r.b * r.w_max * r.w_max;
  return sum;
}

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
  if (layout != RotorLayout::kCustom) {
    positive("arm_length", l);
    positive("lift_coefficient", b);
    positive("drag_coefficient", c);
    positive("rotor_speed_max", w_max);
    const bool w_max_ok = std::isfinite(w_max) && w_max > 0.0;  // else named above alone
    if (w_max_ok && !(std::isfinite(w_min) && w_min >= 0.0 && w_min < w_max)) {
      errors.push_back({.key_path = prefix + "rotor_speed_min",
                        .message = "expected a speed >= 0 and below rotor_speed_max, got " +
                                   FormatNumber(w_min)});
    }
    if (!(std::isfinite(motor_time_constant) && motor_time_constant >= 0.0 &&
          motor_time_constant <= 10.0)) {
      errors.push_back({.key_path = prefix + "motor_time_constant",
                        .message = "expected a time constant in [0, 10] s, got " +
                                   FormatNumber(motor_time_constant)});
    }
  }
  if (!errors.empty()) return errors;
  const std::vector<Rotor> rotors = Rotors();
  for (const RotorSetError& e : RotorSetErrors(rotors, prefix + "rotors")) {
    errors.push_back({.key_path = e.key_path, .message = e.message});
  }
  if (!errors.empty()) return errors;
  if (MaxThrust() <= HoverThrust()) {
    const char* key = layout == RotorLayout::kCustom ? "rotors" : "rotor_speed_max";
    errors.push_back({.key_path = prefix + key,
                      .message = "sum b w_max^2 = " + std::to_string(MaxThrust()) +
                                 " N cannot lift m g = " + std::to_string(HoverThrust()) +
                                 " N: the rotor limit is below hover"});
    return errors;
  }
  // Hover at zero torque must be inside the rotor limits (a high idle speed can forbid it).
  const Allocator alloc(rotors);
  const RotorVector w2 = alloc.Unconstrained(Eigen::Vector4d(HoverThrust(), 0.0, 0.0, 0.0));
  if ((w2.array() > alloc.upper().array()).any()) {
    errors.push_back({.key_path = prefix + (layout == RotorLayout::kCustom ? "rotors" : "rotor_speed_max"),
                      .message = "hover thrust m g = " + FormatNumber(HoverThrust()) +
                                 " N needs a rotor above its fastest speed in the minimum-norm "
                                 "allocation: the rotors are too weak where they sit"});
  }
  if ((w2.array() < alloc.lower().array()).any()) {
    errors.push_back({.key_path = prefix + (layout == RotorLayout::kCustom ? "rotors" : "rotor_speed_min"),
                      .message = "hover thrust m g = " + FormatNumber(HoverThrust()) +
                                 " N needs a rotor below its slowest speed: the idle speed is too high"});
  }
  return errors;
}

}  // namespace quadtune::model
