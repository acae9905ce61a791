# The mission of crazyflie_2x.yaml (same trajectory, disturbances, noise, goals and starting
# gains) flown on the plant a Crazyflie 2.x actually is: an X quad whose controller's (F, tau)
# is allocated to four rotors, clipped to their speed limits and passed through a motor lag
# (docs/actuation.md). The airframe sources are those of crazyflie_2x.yaml:
# [CF-SDF] Bitcraze's Gazebo model of the Crazyflie (github.com/bitcraze/crazyflie-simulation,
#   simulator_files/gazebo/crazyflie/model.sdf); [CF-THRUST] Bitcraze's thrust measurement.
# The motor time constant is ASSUMED: 0.025 s, the spin-down constant of the PX4 / RotorS Gazebo
# motor model (timeConstantDown 0.025 s, timeConstantUp 0.0125 s; we have one constant and take
# the slower). We found no measured value for the Crazyflie's motors.
schema_version: 1
name: crazyflie_2x_rotors
description: "Crazyflie 2.x class micro quad (28 g) on its X rotor geometry with motor lag and allocation limits: the mission of crazyflie_2x.yaml"
airframe:
  mass: 0.0282                              # kg, [CF-SDF] 0.025 body + 4 x 0.0008 propellers
  inertia: [1.6572e-5, 1.6656e-5, 2.9262e-5]  # kg m^2, [CF-SDF]
  gravity: 9.81                             # m/s^2
  layout: quad_x                            # rotors at (+-0.031, +-0.031) m, [CF-SDF]
  arm_length: 0.0438                        # m, |(0.031, 0.031)|
  lift_coefficient: 2.16e-8                 # N s^2/rad^2, from [CF-THRUST]
  drag_coefficient: 1.288e-10               # N m s^2/rad^2, momentConstant 0.005964552 m * b
  rotor_speed_max: 2618                     # rad/s, [CF-SDF] maxRotVelocity
  motor_time_constant: 0.025                # s, ASSUMED (see above)
actuation:
  model: rotors                             # allocation, rotor limits, motor lag
controller:
  type: dob_dsc
  gains:                                    # hand-picked start: the paper's, about 2x faster
    K1: [6, 6, 6]
    K2: [10, 10, 10]
    K3: [10, 10, 10]
    L1: [10, 10, 10]
    L2: [30, 30, 30]
    Gamma_p: [2, 2, 2]
    Gamma1: [0.01, 0.01]
    Gamma2: [0.01, 0.01, 0.01]
    eps2: 0.5
simulation:
  duration: 20                              # s
  loop: continuous
  integrator: dopri5                        # error-controlled, as ha_park_2022_tune.yaml
  rtol: 1.0e-5
  atol: 1.0e-7
  sample_period: 0.005                      # s
  noise_period: 0.002                       # s, measurement noise held over 2 ms (noisy scenario)
  tilt_limit_deg: 85
  position_error_limit: 20                  # m
metrics:
  steady_state_from: 8                      # s: after two laps of the figure-eight
  settling_band: 0.05                       # rad, on ||q - q_d||
output:
  trace_period: 0.05                        # s
tuning:
  # All eight gain matrices, one value each, on log scales. Lower bounds are Theorem 1's
  # structural conditions (K1, K2, L1, L2 > 1/2, K3 > 0) with a margin.
  gains:
    K1: {min: 0.6, max: 20, scale: log, tie: all}
    K2: {min: 0.6, max: 30, scale: log, tie: all}
    K3: {min: 0.5, max: 50, scale: log, tie: all}
    L1: {min: 0.6, max: 50, scale: log, tie: all}
    L2: {min: 0.6, max: 100, scale: log, tie: all}
    Gamma_p: {min: 0.2, max: 5, scale: log, tie: all}
    Gamma1: {min: 0.002, max: 0.1, scale: log, tie: all}
    Gamma2: {min: 0.002, max: 0.1, scale: log, tie: all}
  goals:
    - {metric: rmse_steady, target: 0.005}             # m: 5 mm on a 2 m x 1 m figure-eight
    # N m, peak |tau| (transient): half the roll torque the rotors give about hover,
    # 2 l b w_h^2 = 6.1e-3 N m (w_h^2 = m g / 4b), so that the transient peak keeps clear of
    # the rotor limits (see the note on the hard goal).
    - {metric: torque_abs_max, target: 0.003}
    - {metric: input_overshoot_thrust, target: 0.3}    # (max F - max_ss F) / max_ss F
    # Hard: no saturated sample at all. A target must be > 0 (cost/objective.h Validate), and
    # one saturated sample of the 4001 is a fraction of 2.5e-4, so any target below that means
    # "none"; 1e-6 keeps the constraint value/target - 1 graded (-1 when none, 249 for one
    # sample, 4e5 when 40% saturate) so that the optimiser sees how far it is from feasible.
    - {metric: saturation_fraction, target: 1.0e-6, hard: true}
    # The hard goal holds on these scenarios only (one noise realisation, samples every 5 ms)
    # and keeps no margin by itself: an optimiser may end on the constraint. With the torque
    # target at 2/3 of the authority (0.004 N m) the tuned gains saturated one sample on 2 of
    # 11 other noise seeds; with 0.003 N m, none of seeds 8-19 saturates (peak w_i^2 <= 0.87
    # w_max^2).
  aggregate: max
  scenarios: worst
  starts: 1
  seed: 1
  evaluations: 500                      # the default search: cmaes, then minimax (docs/tuning.md)
scenarios:
  - name: figure_eight
    reference:
      # x = 1.0 cos(1.8 t), y = 0.5 sin(3.6 t), z = 1 + 0.3 sin(1.2 t): a 2 m x 1 m
      # figure-eight every 3.5 s while bobbing 0.6 m, up to 2.57 m/s and 6.9 m/s^2 (0.70 g)
      # horizontally; |a - g| up to 1.26 g of the 2.14 g the rotors can give (tilt ~40 deg).
      type: lissajous
      center: [0, 0, 1.0]
      amplitude: [1.0, 0.5, 0.3]
      omega: [1.8, 3.6, 1.2]
      phase_deg: [90, 0, 0]
      yaw: 0
    # A standing start: at rest, 0.2 m from the start of the path (which moves at 1.8 m/s
    # there), tilted 3 deg. Unlike quad_450.yaml, this start is flyable without saturation.
    initial_state:
      p: [0.85, -0.1, 0.9]
      p_dot: [0, 0, 0]
      q_deg: [3, -3, 0]
      q_dot: [0, 0, 0]
    force_disturbance:                      # [m/s^2] = N/kg
      # A steady draft plus a gust: about 0.26 m/s^2 per m/s of wind from rotor drag for a
      # hovering Crazyflie is our order-of-magnitude ASSUMPTION; the gust (2 m/s class) rises
      # over 0.5 s at t = 12 s; a slow 0.2 Hz oscillation on top.
      constant: [0.2, -0.1, 0]
      sinusoids:
        - {axis: x, amplitude: 0.3, frequency_hz: 0.2}
        - {axis: z, amplitude: 0.2, frequency_hz: 0.3, phase_deg: 45}
      steps:
        - {time: 12, rise_time: 0.5, value: [0.5, 0.3, 0]}
    torque_disturbance:
      # ASSUMED: propeller imbalance / CoM offset of ~0.5 mm: 1.5e-4 N m on roll and pitch at
      # 2 Hz and 1.5 Hz, 1e-5 N m on yaw (the yaw authority 4 c w_h^2 is only 1.6e-3 N m).
      sinusoids:
        - {axis: x, amplitude_Nm: 1.5e-4, frequency_hz: 2}
        - {axis: y, amplitude_Nm: 1.5e-4, frequency_hz: 1.5, phase_deg: 30}
        - {axis: z, amplitude_Nm: 1.0e-5, frequency_hz: 0.5}
  - name: figure_eight_noisy
    # The same flight with measurement noise on the attitude and its rate, held over 2 ms
    # (simulation.noise_period; the Crazyflie's attitude loop runs at 500 Hz). ASSUMED levels
    # of a small MEMS IMU and its estimator: 0.2 deg rms on q, 0.3 deg/s rms on q'.
    reference:
      type: lissajous
      center: [0, 0, 1.0]
      amplitude: [1.0, 0.5, 0.3]
      omega: [1.8, 3.6, 1.2]
      phase_deg: [90, 0, 0]
      yaw: 0
    initial_state:
      p: [0.85, -0.1, 0.9]
      p_dot: [0, 0, 0]
      q_deg: [3, -3, 0]
      q_dot: [0, 0, 0]
    force_disturbance:
      constant: [0.2, -0.1, 0]
      sinusoids:
        - {axis: x, amplitude: 0.3, frequency_hz: 0.2}
        - {axis: z, amplitude: 0.2, frequency_hz: 0.3, phase_deg: 45}
      steps:
        - {time: 12, rise_time: 0.5, value: [0.5, 0.3, 0]}
    torque_disturbance:
      sinusoids:
        - {axis: x, amplitude_Nm: 1.5e-4, frequency_hz: 2}
        - {axis: y, amplitude_Nm: 1.5e-4, frequency_hz: 1.5, phase_deg: 30}
        - {axis: z, amplitude_Nm: 1.0e-5, frequency_hz: 0.5}
    noise: {q_variance_rad2: 1.2e-5, q_dot_variance_rad2_s2: 2.7e-5, seed: 7}
