# Smoke problem: the paper's airframe and mission over 6 s with small tuning budgets, so that
# end-to-end tests of simulate, tune (threads, resume) and verify run in a second or two.
schema_version: 1
name: smoke
description: "A 6 s version of the tuned paper problem, small budgets: for quick end-to-end tests"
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
  type: dob_dsc
  gains:                              # Section 4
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
  duration: 6                         # s
  loop: continuous
  integrator: dopri5                  # error-controlled: accurate for any gains in the box
  rtol: 1.0e-5
  atol: 1.0e-7
  sample_period: 0.005                # s; steady RMSE on a 5 ms grid (0.002% from 1 ms, README)
  tilt_limit_deg: 85
  position_error_limit: 100           # m
metrics:
  steady_state_from: 3                # s
  settling_band: 0.05                 # rad, on ||q - q_d||
output:
  trace_period: 0.05                  # s
tuning:
  # Every gain of (15)-(28) except eps2, one value per gain (the paper's gains are isotropic),
  # on log scales: the boxes span a decade or more.
  gains:
    K1: {min: 0.6, max: 20, scale: log, tie: all}
    K2: {min: 0.6, max: 30, scale: log, tie: all}
    K3: {min: 0.5, max: 50, scale: log, tie: all}
    L1: {min: 0.6, max: 50, scale: log, tie: all}
    L2: {min: 0.6, max: 100, scale: log, tie: all}
    Gamma_p: {min: 0.2, max: 5, scale: log, tie: all}
    Gamma1: {min: 0.002, max: 0.05, scale: log, tie: all}
    Gamma2: {min: 0.002, max: 0.05, scale: log, tie: all}
  # Soft goals, normalised by their targets (systune style), the worst of them minimised.
  # The targets are what the paper's gains reach, so a cost below 1 beats them on every goal.
  goals:
    - {metric: rmse_steady, target: 0.0089}              # m
    - {metric: torque_abs_max, target: 22.1}             # N m, peak |tau| (transient)
    - {metric: input_overshoot_thrust, target: 0.461}    # (max F - max_ss F) / max_ss F
  aggregate: max
  scenarios: worst
  starts: 2
  seed: 1
  stages:
    - {algorithm: GN_CRS2_LM, evaluations: 40}
    - {algorithm: LN_BOBYQA, evaluations: 30}
    - {algorithm: ceres, evaluations: 40}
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
