# The 450 mm quad of hover_450_certified.yaml with filter constants an autopilot can run:
# Gamma_1 = Gamma_2 = 0.01 s (a 100 rad/s command filter) instead of Theorem 1's 1e-7 s.
# Theorem 1 cannot certify these gains for any mission (README, "Certificates": it needs
# Gamma_2 < ~2 c0 Gamma_1^4); the quadratic certificate proves them
# (quadtune verify problems/hover_450_practical.yaml --theorem quadratic;
# docs/quadratic-certificate.md).
#
# Airframe: the PX4 SITL "iris" model (3DR Iris; PX4-SITL_gazebo-classic models/iris/iris.sdf):
# mass 1.5 kg, inertia diag(0.029125, 0.029125, 0.055225) kg m^2, rotors at (+-0.13, +-0.22) m,
# motorConstant 5.84e-06 N s^2/rad^2, momentConstant 0.06 m, maxRotVelocity 1100 rad/s.
schema_version: 1
name: hover_450_practical
description: "1.5 kg 450 mm quad (PX4 iris) hovering against slow gusts, with 10 ms filters"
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
    Gamma2: [0.01, 0.01, 0.01]            # s
    eps2: 0.01
simulation:
  duration: 20                            # s: the slowest linear mode is -1 1/s
  loop: continuous
  integrator: rk4
  step: 1.0e-3                            # s, Gamma_2 / 10
  sample_period: 0.001                    # s
  noise_period: 0.001                     # s (no noise in this problem)
  tilt_limit_deg: 85
  position_error_limit: 100
metrics:
  steady_state_from: 10                   # s
  settling_band: 0.05
output:
  trace_period: 0.01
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
