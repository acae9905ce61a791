# Resolved problem written by quadtune: every value, defaults included.
schema_version: 1
name: "ha_park_2022_rbsmc"
description: "Section 4 of Ha & Park flown by RB-SMC (reconstruction of [36]) with hand-picked starting gains"
airframe:
  mass: 4.3399999999999999
  inertia: [0.082000000000000003, 0.084500000000000006, 0.13769999999999999]
  gravity: 9.8000000000000007
  arm_length: 0.315
  lift_coefficient: 5.0000000000000002e-05
  drag_coefficient: 4.0019999999999997e-08
  rotor_speed_max: 900
controller:
  type: rb_smc
  gains:
    l1: [5.6148510533745437, 5.6148510533745437, 5.6148510533745437]
    l2: [0.64214324851409466, 0.64214324851409466, 0.64214324851409466]
    eta: [6.1788437887450058, 6.1788437887450058, 6.1788437887450058]
    delta_p: 0.080000000000000002
    c: [58.576584852422457, 58.576584852422457, 58.576584852422457]
    eps: [2.9448971460249376, 2.9448971460249376, 2.9448971460249376]
    k: [3.3303705004831388, 3.3303705004831388, 3.3303705004831388]
    delta_a: 0.10000000000000001
    omega_n: 49.166236158586344
    zeta: 1
  options:
    switching: tanh
    thrust_inversion: attitude_coupled
    attitude_derivatives: filter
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
tuning:
  gains:
    l1: {min: 0.29999999999999999, max: 6, scale: log, tie: all}
    l2: {min: 0.29999999999999999, max: 10, scale: log, tie: all}
    eta: {min: 0.5, max: 10, scale: log, tie: all}
    c: {min: 3, max: 60, scale: log, tie: all}
    eps: {min: 0.5, max: 20, scale: log, tie: all}
    k: {min: 3, max: 60, scale: log, tie: all}
    omega_n: {min: 15, max: 80, scale: log, tie: all}
  goals:
    - {metric: rmse_steady, target: 0.0088999999999999999, weight: 1, hard: true}
    - {metric: torque_abs_max, target: 22.100000000000001, weight: 1, hard: false}
    - {metric: input_overshoot_thrust, target: 0.46100000000000002, weight: 1, hard: false}
  aggregate: max
  scenarios: worst
  starts: 2
  seed: 1
  xtol_rel: 0.0001
  stages:
    - {algorithm: GN_ISRES, evaluations: 400}
    - {algorithm: LN_COBYLA, evaluations: 200}
