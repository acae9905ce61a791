# The mission of heavy_lift.yaml (same trajectory, disturbances, noise, goals and starting
# gains) flown by a hexacopter of the class (the DJI Matrice 600 is a hexa), on the rotor plant:
# the controller's (F, tau) is allocated to six rotors, clipped to their limits and lagged
# (docs/actuation.md). Everything is ASSUMED, as in heavy_lift.yaml, and derived here:
# - the same 22 in propellers (b = 3.03e-4 N s^2/rad^2, c = 1.21e-5 N m s^2/rad^2) on six arms
#   of 0.55 m at 30 + 60 k degrees, spins alternating;
# - thrust-to-weight kept at 2.0: 6 b w_max^2 = 2 m g gives w_max = sqrt(2 * 15 * 9.81 /
#   (6 * 3.03e-4)) = 402 rad/s (hover at 284 rad/s, 71% of w_max);
# - mass kept at 15 kg with six 0.9 kg pods and six 0.35 kg arms, so a 7.5 kg central block
#   (0.35 x 0.35 x 0.30 m):
#     Jxx = Jyy = 0.9 * 0.55^2 * 3 + 0.35 * 0.55^2 / 3 * 3 + 7.5 * (0.35^2 + 0.30^2) / 12
#               = 0.817 + 0.106 + 0.133 = 1.06 kg m^2
#     Jzz = 6 * 0.9 * 0.55^2 + 6 * 0.35 * 0.55^2 / 3 + 7.5 * 2 * 0.35^2 / 12
#         = 1.634 + 0.212 + 0.153 = 2.00 kg m^2
#   (sum over the six arms of sin^2 of their angles is 3);
# - motor time constant 0.05 s: ASSUMED for 22 in propellers ("tens of milliseconds").
schema_version: 1
name: heavy_lift_hexa
description: "Heavy-lift class hexacopter (15 kg, assumed numbers) with motor lag and allocation limits: the mission of heavy_lift.yaml"
airframe:
  mass: 15.0                          # kg, ASSUMED (as heavy_lift.yaml)
  inertia: [1.06, 1.06, 2.00]         # kg m^2, ASSUMED mass split for six pods (see above)
  gravity: 9.81                       # m/s^2
  layout: hexa_x                      # six rotors at 30 + 60 k degrees
  arm_length: 0.55                    # m, ASSUMED (as heavy_lift.yaml)
  lift_coefficient: 3.03e-4           # N s^2/rad^2, the 22 in propeller of heavy_lift.yaml
  drag_coefficient: 1.21e-5           # N m s^2/rad^2, as heavy_lift.yaml
  rotor_speed_max: 402                # rad/s, ASSUMED: thrust-to-weight 2.0 with six rotors
  motor_time_constant: 0.05           # s, ASSUMED (22 in propellers: tens of milliseconds)
actuation:
  model: rotors                       # allocation, rotor limits, motor lag
controller:
  type: dob_dsc
  gains:                              # hand-picked start: Section 4 of Ha & Park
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
  duration: 25                        # s
  loop: continuous
  integrator: dopri5                  # error-controlled, as ha_park_2022_tune.yaml
  rtol: 1.0e-5
  atol: 1.0e-7
  sample_period: 0.005                # s
  noise_period: 0.004                 # s, measurement noise held over 4 ms (250 Hz)
  tilt_limit_deg: 85
  position_error_limit: 100           # m
metrics:
  steady_state_from: 10               # s: after more than one lap
  settling_band: 0.05                 # rad, on ||q - q_d||
output:
  trace_period: 0.05                  # s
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
    - {metric: rmse_steady, target: 0.02}              # m: 2 cm on a 12 m x 6 m figure-eight
    # N m, peak |tau| (transient): half the roll torque about hover (40 N m, see above), so
    # that the transient peak keeps clear of the rotor limits (see the note on the hard goal).
    - {metric: torque_abs_max, target: 20}
    - {metric: input_overshoot_thrust, target: 0.3}    # (max F - max_ss F) / max_ss F
    # Hard: no saturated sample at all. A target must be > 0 (cost/objective.h Validate), and
    # one saturated sample of the 5001 is a fraction of 2.0e-4, so any target below that means
    # "none"; 1e-6 keeps the constraint value/target - 1 graded (-1 when none, 199 for one
    # sample, 4e5 when 40% saturate) so that the optimiser sees how far it is from feasible.
    - {metric: saturation_fraction, target: 1.0e-6, hard: true}
    # The hard goal holds on these scenarios only (one noise realisation, samples every 5 ms)
    # and keeps no margin by itself: an optimiser may end on the constraint. Here the torque
    # goal binds instead. Checked on noise seeds 8-19 with the tuned gains: none saturates
    # (peak w_i^2 <= 0.92 w_max^2); a tune with the torque target at 27 N m (2/3 of the
    # authority) gave nearly the same gains, also clean on seeds 8-18.
  aggregate: max
  scenarios: worst
  starts: 1
  seed: 1
  evaluations: 500                      # the default search: cmaes, then minimax (docs/tuning.md)
scenarios:
  - name: figure_eight_climb
    reference:
      # x = 6 cos(0.7 t), y = 3 sin(1.4 t), z = 10 + 1.5 sin(0.35 t): a 12 m x 6 m
      # figure-eight every 9.0 s, climbing and descending 3 m every 18 s; up to 5.95 m/s and
      # 6.2 m/s^2 (0.64 g) horizontally, |a - g| up to 1.20 g of the 2.0 g the rotors give.
      type: lissajous
      center: [0, 0, 10]
      amplitude: [6, 3, 1.5]
      omega: [0.7, 1.4, 0.35]
      phase_deg: [90, 0, 0]
      yaw: 0
    initial_state:
      # Joining the path in flight: p_r(0) = (6, 0, 10), v_r(0) = (0, 4.2, 0.525) m/s, trim
      # pitch atan(-6*0.7^2/9.81) = -16.7 deg. Offsets: position (-0.4, -0.3, -0.3) m
      # (0.58 m), velocity (0.4, -0.6, -0.3) m/s, attitude (2, 4.7, 8) deg.
      p: [5.6, -0.3, 9.7]
      p_dot: [0.4, 3.6, 0.225]
      q_deg: [2, -12, 8]
      q_dot: [0, 0, 0]
    force_disturbance:                # [m/s^2] = N/kg
      # ASSUMED: a steady wind (0.5 m/s^2 = 7.5 N of drag), slow turbulence, and a gust of
      # 0.9 m/s^2 (13.5 N, the drag of a ~8 m/s gust on ~0.3 m^2 of frame and payload)
      # rising over 1 s at t = 14 s.
      constant: [0.5, -0.2, 0]
      sinusoids:
        - {axis: x, amplitude: 0.3, frequency_hz: 0.2}
        - {axis: y, amplitude: 0.3, frequency_hz: 0.13, phase_deg: 60}
        - {axis: z, amplitude: 0.2, frequency_hz: 0.3}
      steps:
        - {time: 14, rise_time: 1.0, value: [0.6, 0.7, -0.2]}
    torque_disturbance:
      # ASSUMED: a 7 mm centre-of-mass offset (1.0 N m on roll and pitch, constant, given here
      # as 1.0 / 0.79 = 1.266 rad/s^2), gust-induced moments of 1.5 N m at 0.5-0.8 Hz and
      # 0.3 N m on yaw.
      constant_rad_s2: [1.266, -1.266, 0]
      sinusoids:
        - {axis: x, amplitude_Nm: 1.5, frequency_hz: 0.8}
        - {axis: y, amplitude_Nm: 1.5, frequency_hz: 0.5, phase_deg: 30}
        - {axis: z, amplitude_Nm: 0.3, frequency_hz: 0.3}
  - name: figure_eight_climb_noisy
    # The same flight with measurement noise on the attitude and its rate, held over 4 ms.
    # ASSUMED levels of an autopilot-class IMU and estimator: 0.2 deg rms on q, 0.5 deg/s
    # rms on q'.
    reference:
      type: lissajous
      center: [0, 0, 10]
      amplitude: [6, 3, 1.5]
      omega: [0.7, 1.4, 0.35]
      phase_deg: [90, 0, 0]
      yaw: 0
    initial_state:
      p: [5.6, -0.3, 9.7]
      p_dot: [0.4, 3.6, 0.225]
      q_deg: [2, -12, 8]
      q_dot: [0, 0, 0]
    force_disturbance:
      constant: [0.5, -0.2, 0]
      sinusoids:
        - {axis: x, amplitude: 0.3, frequency_hz: 0.2}
        - {axis: y, amplitude: 0.3, frequency_hz: 0.13, phase_deg: 60}
        - {axis: z, amplitude: 0.2, frequency_hz: 0.3}
      steps:
        - {time: 14, rise_time: 1.0, value: [0.6, 0.7, -0.2]}
    torque_disturbance:
      constant_rad_s2: [1.266, -1.266, 0]
      sinusoids:
        - {axis: x, amplitude_Nm: 1.5, frequency_hz: 0.8}
        - {axis: y, amplitude_Nm: 1.5, frequency_hz: 0.5, phase_deg: 30}
        - {axis: z, amplitude_Nm: 0.3, frequency_hz: 0.3}
    noise: {q_variance_rad2: 1.2e-5, q_dot_variance_rad2_s2: 7.6e-5, seed: 7}
