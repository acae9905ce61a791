# A 450 mm class quadrotor (1.5 kg) flying a fast climbing circle against wind, set up for
# `quadtune tune` with rotor saturation as a hard goal.
#
# Airframe: the PX4 SITL "iris" model (3DR Iris, 450 mm class), the numbers already cited in
# problems/hover_450_certified.yaml (PX4-SITL_gazebo-classic, models/iris/iris.sdf.jinja):
# mass 1.5 kg, inertia diag(0.029125, 0.029125, 0.055225) kg m^2, rotors at (+-0.13, +-0.22) m
# from the centre (arm sqrt(0.13^2 + 0.22^2) = 0.2555 m), motorConstant 5.84e-06 N s^2/rad^2,
# momentConstant 0.06 m (so c = 0.06 * b), maxRotVelocity 1100 rad/s.
# Derived: max total thrust 4 b w_max^2 = 28.3 N, thrust-to-weight 1.92, hover at 793 rad/s
# per rotor (72% of w_max); about hover the rotors give 2 l b (w_max^2 - w_h^2) = 1.73 N m of
# roll/pitch torque and 4 c (w_max^2 - w_h^2) = 0.81 N m of yaw torque.
#
# Mixer convention: our mixer (src/model/mixer.h, (3) of Ha & Park) is a '+' quad with l the
# distance from the centre to a rotor; the iris is not a '+' quad (its rotors sit off both
# body axes). We use the centre-to-rotor distance as l, as hover_450_certified.yaml does; the
# real geometry has more roll/pitch authority per unit of rotor-speed budget (all four rotors
# act on both axes), so the saturation check is conservative for roll and pitch and exact for
# thrust and yaw.
schema_version: 1
name: quad_450
description: "450 mm class quad (PX4 iris, 1.5 kg): fast climbing circle in gusty wind; tuned without rotor saturation"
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
  gains:                                  # hand-picked start: Section 4 of Ha & Park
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
  duration: 20                            # s
  loop: continuous
  integrator: dopri5                      # error-controlled, as ha_park_2022_tune.yaml
  rtol: 1.0e-5
  atol: 1.0e-7
  sample_period: 0.005                    # s
  noise_period: 0.004                     # s, measurement noise held over 4 ms (250 Hz)
  tilt_limit_deg: 85
  position_error_limit: 50                # m
metrics:
  steady_state_from: 8                    # s: after two laps
  settling_band: 0.05                     # rad, on ||q - q_d||
output:
  trace_period: 0.05                      # s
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
    - {metric: rmse_steady, target: 0.01}              # m: 1 cm on a 5 m circle at 3.75 m/s
    # N m, peak |tau| (transient): half the roll torque about hover (1.73 N m, see above), so
    # that the transient peak keeps clear of the rotor limits (see the note on the hard goal).
    - {metric: torque_abs_max, target: 0.85}
    - {metric: input_overshoot_thrust, target: 0.3}    # (max F - max_ss F) / max_ss F
    # Hard: no saturated sample at all. A target must be > 0 (cost/objective.h Validate), and
    # one saturated sample of the 4001 is a fraction of 2.5e-4, so any target below that means
    # "none"; 1e-6 keeps the constraint value/target - 1 graded (-1 when none, 249 for one
    # sample, 4e5 when 40% saturate) so that the optimiser sees how far it is from feasible.
    - {metric: saturation_fraction, target: 1.0e-6, hard: true}
    # The hard goal holds on these scenarios only (one noise realisation, samples every 5 ms)
    # and keeps no margin by itself: an optimiser may end on the constraint. On a 1.6 rad/s
    # circle (|a - g| up to 1.25 g) the tuned gains saturated one sample on 6 of 9 other noise
    # seeds (torque target 1.15 N m), and with 0.85 N m the tuner found only a poor feasible
    # point (RMSE 6.8 cm) that saturated on 6 of 12; at 1.5 rad/s with 0.85 N m none of seeds
    # 8-19 saturates (peak w_i^2 <= 0.94 w_max^2).
  aggregate: max
  scenarios: worst
  starts: 1
  seed: 1
  # The default search (no stages: list): IPOP-CMA-ES ranked by feasibility, then a minimax
  # polish. The shipped gains in problems/tuned/ came from an earlier explicit chain
  # (GN_ISRES 300 -> LN_COBYLA 150 -> ceres 50), which is weaker (README, reports/bench/peers.md).
  evaluations: 500
scenarios:
  - name: climbing_circle
    reference:
      # x = 2.5 cos(1.5 t), y = 2.5 sin(1.5 t), z = 3 + 1.0 sin(0.75 t): a 5 m circle every
      # 4.2 s at 3.75 m/s (5.6 m/s^2, 0.57 g centripetal) climbing and descending 2 m every
      # two laps; up to 3.82 m/s and |a - g| = 1.20 g of the 1.92 g the rotors can give.
      type: lissajous
      center: [0, 0, 3]
      amplitude: [2.5, 2.5, 1.0]
      omega: [1.5, 1.5, 0.75]
      phase_deg: [90, 0, 0]
      yaw: 0
    initial_state:
      # Joining the circle in flight (a hand-over from another flight mode), not from rest:
      # the path starts at p_r(0) = (2.5, 0, 3) with v_r(0) = (0, 3.75, 0.75) m/s and needs a
      # pitch of atan(-5.625/9.81) = -29.8 deg there. Offsets: position (-0.3, -0.3, -0.2) m
      # (0.47 m), velocity (0.5, -0.5, -0.2) m/s, attitude (3, 4.8, 10) deg.
      # From rest instead (level, yawed 10 deg, 0.5 m off), a 500-evaluation tune (seed 1)
      # of this problem found no feasible gains: 1.5% of the samples stayed saturated, all in
      # the first 0.3 s. At t = 0 the 3.75 m/s velocity error and the 30 deg tilt the path
      # needs enter alpha_2 (22) through the coupling term e_1 zeta (which no gain scales)
      # and K_2 e_2, and reach the torque (27) through K_3 >= 0.5: the first torque demand is
      # large for every gain set the tuner tried.
      p: [2.2, -0.3, 2.8]
      p_dot: [0.5, 3.25, 0.55]
      q_deg: [3, -25, 10]
      q_dot: [0, 0, 0]
    force_disturbance:                    # [m/s^2] = N/kg
      # ASSUMED: a steady wind (0.4 m/s^2 ~ 0.6 N of drag on the frame), slow turbulence, and a
      # gust of 1.5 m/s^2 (2.25 N, the drag of a ~6 m/s gust on a 450 class frame is of this
      # order) rising over 0.3 s at t = 11 s.
      constant: [0.4, 0.2, 0]
      sinusoids:
        - {axis: x, amplitude: 0.4, frequency_hz: 0.3}
        - {axis: y, amplitude: 0.3, frequency_hz: 0.17, phase_deg: 60}
        - {axis: z, amplitude: 0.3, frequency_hz: 0.4}
      steps:
        - {time: 11, rise_time: 0.3, value: [1.2, -0.9, 0]}
    torque_disturbance:
      # ASSUMED: a 3 mm centre-of-mass offset (0.05 N m on roll and pitch, constant, given
      # here as 0.05 / 0.029125 = 1.717 rad/s^2) and propeller imbalance of 0.03 N m at 2-3 Hz;
      # 0.01 N m on yaw.
      constant_rad_s2: [1.717, -1.717, 0]
      sinusoids:
        - {axis: x, amplitude_Nm: 0.03, frequency_hz: 3}
        - {axis: y, amplitude_Nm: 0.03, frequency_hz: 2, phase_deg: 30}
        - {axis: z, amplitude_Nm: 0.01, frequency_hz: 0.5}
  - name: climbing_circle_noisy
    # The same flight with measurement noise on the attitude and its rate, held over 4 ms.
    # ASSUMED levels of a PX4-class IMU and estimator: 0.2 deg rms on q, 0.5 deg/s rms on q'.
    reference:
      type: lissajous
      center: [0, 0, 3]
      amplitude: [2.5, 2.5, 1.0]
      omega: [1.5, 1.5, 0.75]
      phase_deg: [90, 0, 0]
      yaw: 0
    initial_state:
      p: [2.2, -0.3, 2.8]
      p_dot: [0.5, 3.25, 0.55]
      q_deg: [3, -25, 10]
      q_dot: [0, 0, 0]
    force_disturbance:
      constant: [0.4, 0.2, 0]
      sinusoids:
        - {axis: x, amplitude: 0.4, frequency_hz: 0.3}
        - {axis: y, amplitude: 0.3, frequency_hz: 0.17, phase_deg: 60}
        - {axis: z, amplitude: 0.3, frequency_hz: 0.4}
      steps:
        - {time: 11, rise_time: 0.3, value: [1.2, -0.9, 0]}
    torque_disturbance:
      constant_rad_s2: [1.717, -1.717, 0]
      sinusoids:
        - {axis: x, amplitude_Nm: 0.03, frequency_hz: 3}
        - {axis: y, amplitude_Nm: 0.03, frequency_hz: 2, phase_deg: 30}
        - {axis: z, amplitude_Nm: 0.01, frequency_hz: 0.5}
    noise: {q_variance_rad2: 1.2e-5, q_dot_variance_rad2_s2: 7.6e-5, seed: 7}
