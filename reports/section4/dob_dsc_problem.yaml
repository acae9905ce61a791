# Resolved problem written by quadtune: every value, defaults included.
schema_version: 1
name: "ha_park_2022"
description: "Section 4 of Ha & Park: DOB-DSC with the paper's gains, constant d, sinusoidal tau_d"
airframe:
  mass: 4.3399999999999999
  inertia: [0.082000000000000003, 0.084500000000000006, 0.13769999999999999]
  gravity: 9.8000000000000007
  arm_length: 0.315
  lift_coefficient: 5.0000000000000002e-05
  drag_coefficient: 4.0019999999999997e-08
  rotor_speed_max: 900
controller:
  type: dob_dsc
  gains:
    K1: [3, 3, 3]
    K2: [5, 5, 5]
    K3: [5, 5, 5]
    L1: [10, 10, 10]
    L2: [10, 10, 10]
    Gamma_p: [1, 1, 1]
    Gamma1: [0.01, 0.01]
    Gamma2: [0.01, 0.01, 0.01]
    eps2: 0.5
simulation:
  duration: 60
  loop: continuous
  integrator: rk4
  step: 0.001
  rtol: 9.9999999999999995e-07
  atol: 1e-08
  max_step: 0.050000000000000003
  control_rate_hz: 500
  sample_period: 0.001
  noise_period: 0
  tilt_limit_deg: 85
  position_error_limit: 100
  max_steps: 20000000
metrics:
  steady_state_from: 20
  settling_band: 0.050000000000000003
output:
  trace_period: 0.050000000000000003
scenarios:
  - name: "nominal"
    reference:
      type: sinusoids
      x:
        offset: 0
        terms: [{amplitude: 5, omega: 0.31415926535897931, phase: 1.5707963267948966}]
      y:
        offset: 0
        terms: [{amplitude: 4, omega: 0.31415926535897931, phase: 0}]
      z:
        offset: 0
        terms: [{amplitude: 5, omega: 0.052359877559829883, phase: 0}]
      psi:
        offset: 0.78539816339744828
        terms: []
    initial_state:
      p: [0, -3, 1]
      p_dot: [0, 0, 0]
      q: [0, 0, 0]
      q_dot: [0, 0, 0]
    force_disturbance:
      constant: [2.5, 1.25, 2]
      sinusoids: []
      steps: []
    torque_disturbance:
      constant_rad_s2: [0, 0, 0]
      sinusoids: [{axis: x, amplitude_rad_s2: 7.0408569413369007, omega: 25.132741228718345, phase: 0}, {axis: y, amplitude_rad_s2: 6.8325475643742699, omega: 3.1415926535897931, phase: 0}, {axis: z, amplitude_rad_s2: 4.1928124124155834, omega: 12.566370614359172, phase: 1.5707963267948966}]
      steps: []
    noise: {q_variance_rad2: 0, q_dot_variance_rad2_s2: 0, seed: 0}
    mass_scale: 1
  - name: "noise"
    reference:
      type: sinusoids
      x:
        offset: 0
        terms: [{amplitude: 5, omega: 0.31415926535897931, phase: 1.5707963267948966}]
      y:
        offset: 0
        terms: [{amplitude: 4, omega: 0.31415926535897931, phase: 0}]
      z:
        offset: 0
        terms: [{amplitude: 5, omega: 0.052359877559829883, phase: 0}]
      psi:
        offset: 0.78539816339744828
        terms: []
    initial_state:
      p: [0, -3, 1]
      p_dot: [0, 0, 0]
      q: [0, 0, 0]
      q_dot: [0, 0, 0]
    force_disturbance:
      constant: [2.5, 1.25, 2]
      sinusoids: []
      steps: []
    torque_disturbance:
      constant_rad_s2: [0, 0, 0]
      sinusoids: [{axis: x, amplitude_rad_s2: 7.0408569413369007, omega: 25.132741228718345, phase: 0}, {axis: y, amplitude_rad_s2: 6.8325475643742699, omega: 3.1415926535897931, phase: 0}, {axis: z, amplitude_rad_s2: 4.1928124124155834, omega: 12.566370614359172, phase: 1.5707963267948966}]
      steps: []
    noise: {q_variance_rad2: 0.001, q_dot_variance_rad2_s2: 0.001, seed: 1}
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
