# A problem that Theorem 1 of Ha & Park certifies in strict mode (quadtune verify): a 1.5 kg,
# 450 mm class quadrotor holding a hover setpoint against slowly varying disturbances. On
# interval evidence (quadtune verify problems/hover_450_certified.yaml --evidence interval) the
# certificate is a proof for the region it states; on the default set-sampled evidence it is
# "certified on sampled evidence" (README, Certificates).
#
# Airframe: the PX4 SITL "iris" model (3DR Iris, 450 mm class; PX4-SITL_gazebo-classic,
# models/iris/iris.sdf.jinja): mass 1.5 kg, inertia diag(0.029125, 0.029125, 0.055225) kg m^2,
# rotors at (+-0.13, +-0.22) m from the centre (arm sqrt(0.13^2 + 0.22^2) = 0.2555 m),
# motorConstant 5.84e-06 N s^2/rad^2, momentConstant 0.06 m (so c = 0.06 * b), maxRotVelocity
# 1100 rad/s (hover at 793 rad/s per rotor, thrust-to-weight 1.9).
#
# Why these gains: the conditions of Theorem 1 are demanding. Gamma1* > 0 needs
# 1/Gamma_1 > Psi_max/2 >= zeta^2/2 ~ g^2/2 = 48, so Gamma_1 < ~0.02 s; alpha_2 contains
# Gamma_1^-1 w_1, so beta_2 >= |w_1|/Gamma_1^2 ~ sqrt(2 mu_2)/Gamma_1^2, and Gamma2* > 0 with
# mu_0 < mu_2 then forces Gamma_2 < ~2 c0 Gamma_1^4 ~ 1e-7 s. Gamma_2 = 1e-7 s is a filter far
# faster than any real autopilot runs: it is what the theorem asks for, not a tuning advice.
# The simulation therefore integrates at 1e-7 s (RK4 on the 1/Gamma_2 = 1e7 1/s mode: h/Gamma_2 = 1)
# over a short horizon.
schema_version: 1
name: hover_450_certified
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
    Gamma2: [1.0e-7, 1.0e-7, 1.0e-7]
    eps2: 0.01
simulation:
  duration: 0.2                           # s: 2e6 RK4 steps
  loop: continuous
  integrator: rk4
  step: 1.0e-7                            # s, = Gamma_2
  sample_period: 0.001                    # s
  noise_period: 0.001                     # s (no noise in this problem)
  tilt_limit_deg: 85
  position_error_limit: 100
metrics:
  steady_state_from: 0.1                  # s
  settling_band: 0.05
output:
  trace_period: 0.01
certify:
  mode: strict
  evidence: set-sampled
  mu2_range: [1.0e-6, 10]
  mu2_grid: 16
  mu2_refine: 6
  samples: 2000
  local_starts: 3
  local_evaluations: 400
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
