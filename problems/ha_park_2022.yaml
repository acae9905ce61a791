# Section 4 of Ha & Park, "Disturbance Observer-Based Control for Trajectory Tracking of a
# Quadrotor" [HaPark2022]: the paper problem. Every number the paper states is here; the
# choices it does not state are written out and marked UNSTATED.
schema_version: 1
name: ha_park_2022
description: "Section 4 of Ha & Park: DOB-DSC with the paper's gains, constant d, sinusoidal tau_d"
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
  # UNSTATED: duration, integration method and step. 60 s covers the slowest reference term
  # (5 sin(pi t/60) has period 120 s, so half of it); RK4 at 1 ms as the reference trace.
  duration: 60                        # s
  loop: continuous                    # the paper's law is continuous-time: one 23-state ODE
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
