#include "scenario/scenario.h"

namespace quadtune::scenario {

model::Airframe PlantAirframe(const model::Airframe& model, const Scenario& scenario) {
  model::Airframe plant = model;
  plant.m = model.m * scenario.mass_scale;
  plant.J = model.J.cwiseProduct(scenario.inertia_scale);
  plant.b = model.b * scenario.lift_scale;
  plant.c = model.c * scenario.drag_scale;
  plant.w_max = model.w_max * scenario.rotor_speed_scale;
  for (model::Rotor& r : plant.custom_rotors) {
    r.b *= scenario.lift_scale;
    r.c *= scenario.drag_scale;
    r.w_max *= scenario.rotor_speed_scale;
  }
  return plant;
}

}  // namespace quadtune::scenario
