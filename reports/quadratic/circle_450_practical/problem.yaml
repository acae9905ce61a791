# Resolved problem written by quadtune: every value, defaults included.
schema_version: 1
name: "circle_450_practical"
description: "1.5 kg 450 mm quad (PX4 iris) on a slow 1 m circle against slow gusts, with 10 ms filters"
airframe:
  mass: 1.5
  inertia: [0.029125000000000002, 0.029125000000000002, 0.055225000000000003]
  gravity: 9.8100000000000005
  arm_length: 0.2555
  lift_coefficient: 5.84e-06
  drag_coefficient: 3.5040000000000001e-07
  rotor_speed_max: 1100
controller:
  type: dob_dsc
  gains:
    K1: [2, 2, 2]
    K2: [2, 2, 2]
    K3: [2, 2, 2]
    L1: [3, 3, 3]
    L2: [3, 3, 3]
    Gamma_p: [1, 1, 1]
    Gamma1: [0.01, 0.01]
    Gamma2: [0.01, 0.01, 0.01]
    eps2: 0.01
simulation:
  duration: 40
  loop: continuous
  integrator: rk4
  step: 0.001
  rtol: 9.9999999999999995e-07
  atol: 1e-08
  max_step: 0.050000000000000003
  control_rate_hz: 500
  sample_period: 0.001
  noise_period: 0.001
  tilt_limit_deg: 85
  position_error_limit: 100
  max_steps: 20000000
metrics:
  steady_state_from: 10
  settling_band: 0.050000000000000003
output:
  trace_period: 0.01
scenarios:
  - name: "slow_circle_gusts"
    reference:
      type: sinusoids
      x:
        offset: 0
        terms: [{amplitude: 1, omega: 0.20000000000000001, phase: 1.5707963267948966}]
      y:
        offset: 0
        terms: [{amplitude: 1, omega: 0.20000000000000001, phase: 0}]
      z:
        offset: 1
        terms: []
      psi:
        offset: 0
        terms: []
    initial_state:
      p: [1.01, 0, 1]
      p_dot: [0, 0.20000000000000001, 0]
      q: [0, 0, 0]
      q_dot: [0, 0, 0]
    force_disturbance:
      constant: [0, 0, 0]
      sinusoids: [{axis: x, amplitude: 0.02, omega: 0.10000000000000001, phase: 0}, {axis: y, amplitude: 0.02, omega: 0.10000000000000001, phase: 1}]
      steps: []
    torque_disturbance:
      constant_rad_s2: [0, 0, 0]
      sinusoids: [{axis: x, amplitude_rad_s2: 0.01, omega: 0.20000000000000001, phase: 0}]
      steps: []
    noise: {q_variance_rad2: 0, q_dot_variance_rad2_s2: 0, seed: 0}
    mass_scale: 1
certify:
  mode: strict
  evidence: set-sampled
  mu2_range: [9.9999999999999995e-07, 1000000]
  mu2_grid: 24
  mu2_refine: 8
  samples: 4096
  local_starts: 3
  local_evaluations: 400
  seed: 1
  interval_boxes: 2000
  interval_gap: 0.001
