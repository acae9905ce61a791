# A quadratic-certificate hard goal (tuning.certificate: quadratic): the iris hover of
# problems/hover_450_practical.yaml started from Gamma_2 = 0.03 s, where the quadratic
# certificate does not prove the gains (certify-map, reports/quadratic/). The tuner must move
# Gamma_2 into the proved region while minimising the steady tracking error.
schema_version: 1
name: hover_450_quadratic_goal
description: "iris hover; tune Gamma_2 under the quadratic certificate"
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
    Gamma1: [0.01, 0.01]                  # s
    Gamma2: [0.03, 0.03, 0.03]            # s: not proved
    eps2: 0.01
simulation:
  duration: 12                            # s
  loop: continuous
  integrator: rk4
  step: 1.0e-3                            # s
  sample_period: 0.001                    # s
  noise_period: 0.001                     # s (no noise in this problem)
  tilt_limit_deg: 85
  position_error_limit: 100
metrics:
  steady_state_from: 6                    # s
  settling_band: 0.05
output:
  trace_period: 0.01
tuning:
  gains:
    Gamma2: {min: 3.0e-3, max: 0.05, scale: log, tie: all}
  goals:
    - {metric: rmse_steady, target: 0.01}   # m
  certificate: quadratic
  certificate_search: 200
  starts: 1
  seed: 1
  stages:
    - {algorithm: LN_COBYLA, evaluations: 6}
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
