# Section 4 of Ha & Park [HaPark2022] flown by the paper's comparison controller, RB-SMC
# ("robust backstepping sliding mode control [36]"): the same airframe, simulation settings,
# metrics and scenarios as problems/ha_park_2022.yaml; only the controller differs.
#
# RECONSTRUCTION: [36] is, with high confidence, Chen, Jiang, Zhang, Jiang & Tao, "Robust
# Backstepping Sliding-Mode Control and Observer-Based Fault Estimation for a Quadrotor UAV",
# IEEE Trans. Ind. Electron. 63(8), 2016. Its full text was not available; quadtune's RB-SMC is
# the standard form of the structure its abstract states (backstepping position loop giving
# thrust and desired attitude, sliding-mode attitude loop), written out in
# src/control/rb_smc_controller.h. It is not a transcription of [36].
#
# The paper gives no RB-SMC gains ("trial and error", tanh in place of sgn). The gains below are
# hand-picked STARTING gains (UNSTATED in the paper), for the tuner to tune to DOB-DSC's
# steady-state RMSE later.
schema_version: 1
name: ha_park_2022_rbsmc
description: "Section 4 of Ha & Park flown by RB-SMC (reconstruction of [36]) with hand-picked starting gains"
airframe:
  # m, J, g as in Section 4 (taken there from Lee, Leok & McClamroch, CDC 2010).
  mass: 4.34                          # kg
  inertia: [0.082, 0.0845, 0.1377]    # kg m^2
  gravity: 9.8                        # m/s^2
  # UNSTATED rotor data (the paper never uses the mixer): arm d = 0.315 m and the torque/thrust
  # ratio c/b = 8.004e-4 m are Lee et al.'s; b and w_max are ours, chosen for a 4.3 kg frame:
  # hover at 461 rad/s per rotor, w_max = 900 rad/s gives thrust-to-weight 3.8.
  arm_length: 0.315                   # m
  lift_coefficient: 5.0e-5            # N s^2/rad^2
  drag_coefficient: 4.002e-8          # N m s^2/rad^2  (= 8.004e-4 m * b)
  rotor_speed_max: 900                # rad/s
controller:
  type: rb_smc                        # reconstruction of [36]'s structure, see above
  # Hand-picked starting gains (UNSTATED: the paper tuned RB-SMC "by trial and error" and gives
  # none). They give a steady RMSE of 0.026 m here, near the paper's 0.024 m for RB-SMC; the
  # tuner is meant to replace them.
  gains:
    # Outer loop, backstepping per axis x, y, z. The steady error is set by the tanh boundary
    # layer: inside it the z2 loop has gain l2 + eta/delta_p = 50 1/s, and a constant d leaves
    # about |d_j| / (1 + l1 (l2 + eta/delta_p)) = [16, 8, 13] mm (exactly the root e of
    # (1 + l1 l2) e + eta tanh(l1 e/delta_p) = d_j: [19.2, 8.5, 14.4] mm, which is what the steady
    # RMSE per axis shows). That gain must stay below the
    # command filter's omega_n: linearised there, the position error sees the filter as its
    # actuator, v = -Kd e' - Kp e with Kd = l1 + l2 + eta/delta_p = 53.2, Kp = 1 + l1 (l2 +
    # eta/delta_p) = 151.6, and (Routh, zeta = 1) the loop is stable iff
    # omega_n > (Kd + 4 Kp/Kd)/2 = 32.3 1/s; below it hover against a constant d limit-cycles.
    # l2 is small because at rest v = (1 + l1 l2) e + ..., so with the 5.8 m initial error l1 l2
    # sets the initial tilt (67 deg here, 78 deg with l2 = 1; the tilt limit is 85).
    l1: [3, 3, 3]                     # 1/s
    l2: [0.2, 0.2, 0.2]               # 1/s
    eta: [4, 4, 4]                    # m/s^2; > max |d_j| = 2.5 rejects d (0: pure backstepping)
    delta_p: 0.08                     # m/s, tanh boundary layer of the outer loop
    # Inner loop, sliding mode per angle phi, theta, psi: e decays at c, s at k + eps/delta_a.
    c: [20, 20, 20]                   # 1/s, sliding surface s = e' + c e
    eps: [8, 8, 8]                    # rad/s^2; > the paper's |tau_d| = [7.04, 6.83, 4.19]
    k: [20, 20, 20]                   # 1/s
    delta_a: 0.1                      # rad/s, tanh boundary layer of the inner loop
    # Second-order command filter on phi_d, theta_d: gives the inner loop their first and second
    # derivatives; 1.9x the stability bound 32.3 1/s above.
    omega_n: 60                       # rad/s
    zeta: 1                           # critically damped
  options:
    switching: tanh                   # the paper's variant (tanh in place of sgn); or sgn
    thrust_inversion: attitude_coupled  # F = m (v_z + g)/(c_phi c_theta); or exact
    attitude_derivatives: filter      # command filter; or zero
simulation:
  # UNSTATED: duration, integration method and step. 60 s covers the slowest reference term
  # (5 sin(pi t/60) has period 120 s, so half of it); RK4 at 1 ms as the reference trace.
  duration: 60                        # s
  loop: continuous                    # one ODE: 12 plant states + 4 command-filter states
  integrator: rk4
  step: 0.001                         # s
  sample_period: 0.001                # s, metrics computed on every step
  tilt_limit_deg: 85
  position_error_limit: 100           # m
metrics:
  steady_state_from: 20               # s; UNSTATED window of the "steady-state" RMSE
  settling_band: 0.05                 # rad, on ||q - q_d||
output:
  trace_period: 0.05                  # s, as the independent reference trace
tuning:
  # What `quadtune reproduce` tunes (it replaces the goals by: steady RMSE at most DOB-DSC's as a
  # hard goal, peak torque and thrust overshoot relative to DOB-DSC's as soft goals). The paper
  # tuned RB-SMC "by trial and error"; this is that, done by the tool.
  gains:
    l1: {min: 0.3, max: 6, scale: log, tie: all}
    l2: {min: 0.3, max: 10, scale: log, tie: all}
    eta: {min: 0.5, max: 10, scale: log, tie: all}
    c: {min: 3, max: 60, scale: log, tie: all}
    eps: {min: 0.5, max: 20, scale: log, tie: all}
    k: {min: 3, max: 60, scale: log, tie: all}
    omega_n: {min: 15, max: 80, scale: log, tie: all}
  goals:
    - {metric: rmse_steady, target: 0.0089, hard: true}     # m, DOB-DSC's with the paper's gains
    - {metric: torque_abs_max, target: 22.1}                # N m, DOB-DSC's
    - {metric: input_overshoot_thrust, target: 0.461}       # DOB-DSC's
  aggregate: max
  scenarios: worst
  starts: 2
  seed: 1
  stages:
    - {algorithm: GN_ISRES, evaluations: 400}               # takes the hard goal natively
    - {algorithm: LN_COBYLA, evaluations: 200}
scenarios:
  - name: nominal
    reference:
      # p_r = [5 cos(pi t/10), 4 sin(pi t/10), 5 sin(pi t/60)], psi_r = pi/4
      type: sinusoids
      x: {terms: [{amplitude: 5, omega_over_pi: 0.1, phase_deg: 90}]}   # 5 cos(pi t/10)
      y: {terms: [{amplitude: 4, omega_over_pi: 0.1}]}
      z: {terms: [{amplitude: 5, omega_over_pi: 0.016666666666666666}]}  # pi/60
      psi: {offset: 0.7853981633974483}                                  # pi/4
    initial_state:
      p: [0, -3, 1]                   # m, Section 4
      p_dot: [0, 0, 0]                # UNSTATED: at rest
      q: [0, 0, 0]                    # UNSTATED: level, psi(0) = 0 (so e_23(0) = -pi/4)
      q_dot: [0, 0, 0]                # UNSTATED
    force_disturbance:
      constant: [2.5, 1.25, 2]        # m/s^2, d of Section 4
    torque_disturbance:
      # tau_d = [sin(8 pi t)/sqrt(3)/Jxx, sin(pi t)/sqrt(3)/Jyy, cos(4 pi t)/sqrt(3)/Jzz]:
      # a torque of 1/sqrt(3) N m per axis, divided by that axis' inertia.
      sinusoids:
        - {axis: x, amplitude_Nm: 0.5773502691896258, omega_over_pi: 8}
        - {axis: y, amplitude_Nm: 0.5773502691896258, omega_over_pi: 1}
        - {axis: z, amplitude_Nm: 0.5773502691896258, omega_over_pi: 4, phase_deg: 90}
  - name: noise
    # Section 4, Figure 6: Gaussian noise, mean 0, variance 0.001 on q and q'. UNSTATED: the
    # hold period (one integration step, 1 ms) and the seed.
    reference:
      type: sinusoids
      x: {terms: [{amplitude: 5, omega_over_pi: 0.1, phase_deg: 90}]}
      y: {terms: [{amplitude: 4, omega_over_pi: 0.1}]}
      z: {terms: [{amplitude: 5, omega_over_pi: 0.016666666666666666}]}
      psi: {offset: 0.7853981633974483}
    initial_state: {p: [0, -3, 1], p_dot: [0, 0, 0], q: [0, 0, 0], q_dot: [0, 0, 0]}
    force_disturbance: {constant: [2.5, 1.25, 2]}
    torque_disturbance:
      sinusoids:
        - {axis: x, amplitude_Nm: 0.5773502691896258, omega_over_pi: 8}
        - {axis: y, amplitude_Nm: 0.5773502691896258, omega_over_pi: 1}
        - {axis: z, amplitude_Nm: 0.5773502691896258, omega_over_pi: 4, phase_deg: 90}
    noise: {q_variance_rad2: 0.001, q_dot_variance_rad2_s2: 0.001, seed: 1}
