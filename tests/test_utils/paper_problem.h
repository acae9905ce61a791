// Test builders: the paper's airframe and scenario built in code (independent of the YAML
// loader, so loader tests can compare against it).
#pragma once

#include "control/dob_dsc_controller.h"
#include "model/airframe.h"
#include "scenario/scenario.h"

namespace quadtune::testing {

/// m = 4.34 kg, J = diag(0.082, 0.0845, 0.1377), g = 9.8 (Section 4); rotor data as in
/// problems/ha_park_2022.yaml.
model::Airframe PaperAirframe();
/// Section 4: p(0) = [0, -3, 1], d = [2.5, 1.25, 2], tau_d = [sin(8 pi t)/sqrt3/Jxx,
/// sin(pi t)/sqrt3/Jyy, cos(4 pi t)/sqrt3/Jzz], p_r of (Section 4), psi_r = pi/4.
scenario::Scenario PaperScenario();

}  // namespace quadtune::testing
