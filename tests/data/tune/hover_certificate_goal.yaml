# Test problem of the certificate as a hard tuning goal (tests/tune/tune_cli_test.cc): the
# certified hover problem of problems/hover_450_certified.yaml, shortened to 0.01 s (1e5 RK4
# steps) and with small certify sample counts so that one verification takes ~0.3 s, starting
# from Gamma2 = 1e-5 s, which Theorem 1 does not certify (mu_0 = 2.0 > mu_2). The theorem needs
# Gamma2 ~ 1e-7 s here; the box [1e-7, 1e-4] s contains it (below 1e-7 s the fixed 1e-7 s RK4
# step would be unstable on the 1/Gamma2 mode).
schema_version: 1
name: hover_450_certificate_goal
description: "1.5 kg 450 mm quad (PX4 iris) hovering against slow disturbances; certified in strict mode"
airframe:
  mass: 1.5                               # kg, iris.sdf
  inertia: [0.029125, 0.029125, 0.055225] # kg m^2, iris.sdf
  gravity: 9.81                           # m/s^2
  arm_length: 0.2555                      # m, |(0.13, 0.22)| of iris.sdf rotor poses
  lift_coefficient: 5.84e-6               # N s^2/rad^2, iris.sdf motorConstant
  drag_coefficient: 3.504e-7              # N m s^2/rad^2, momentConstant 0.06 m * b
  rotor_speed_max: 1100                   # rad/s, iris.sdf maxRotVelocity
controller:
  type: dob_dsc
  gains:
    K1: [2, 2, 2]
    K2: [2, 2, 2]
    K3: [2, 2, 2]
    L1: [3, 3, 3]
    L2: [3, 3, 3]
    Gamma_p: [1, 1, 1]
    Gamma1: [0.015, 0.015]
    Gamma2: [1.0e-5, 1.0e-5, 1.0e-5]
    eps2: 0.01
simulation:
  duration: 0.01
  loop: continuous
  integrator: rk4
  step: 1.0e-7                            # s, = Gamma_2
  sample_period: 0.001                    # s
  noise_period: 0.001                     # s (no noise in this problem)
  tilt_limit_deg: 85
  position_error_limit: 100
metrics:
  steady_state_from: 0.005
  settling_band: 0.05
output:
  trace_period: 0.001
tuning:
  gains:
    Gamma2: {min: 1.0e-7, max: 1.0e-4, scale: log, tie: all}
  goals:
    - {metric: rmse_steady, target: 0.01}   # m
  certificate: strict
  starts: 1
  seed: 1
  stages:
    - {algorithm: LN_COBYLA, evaluations: 20}
certify:
  mode: strict
  evidence: set-sampled
  mu2_range: [1.0e-6, 10]
  mu2_grid: 8
  mu2_refine: 3
  samples: 50
  local_starts: 1
  local_evaluations: 200
  seed: 1
scenarios:
  - name: hover_gusts
    reference: {type: setpoint, position: [0, 0, 1], yaw: 0}
    initial_state:                        # 1 cm off the setpoint, at rest, level
      p: [0.01, 0, 1]
      p_dot: [0, 0, 0]
      q: [0, 0, 0]
      q_dot: [0, 0, 0]
    force_disturbance:                    # slow horizontal gusts: 0.02 m/s^2 at 0.1 rad/s
      sinusoids:
        - {axis: x, amplitude: 0.02, omega: 0.1}
        - {axis: y, amplitude: 0.02, omega: 0.1, phase: 1.0}
    torque_disturbance:                   # slow roll torque: 0.01 rad/s^2 at 0.2 rad/s
      sinusoids:
        - {axis: x, amplitude_rad_s2: 0.01, omega: 0.2}
