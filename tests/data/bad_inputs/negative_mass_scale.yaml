# Bad-input case: scenarios[0].mass_scale < 0
# Derived from valid/base.yaml (same line numbers unless lines were cut or added);
# the message it must give is in expected.txt.
schema_version: 1
name: bad_input_base
airframe:
  mass: 4.34
  inertia: [0.082, 0.0845, 0.1377]
  gravity: 9.8
  arm_length: 0.315
  lift_coefficient: 5.0e-5
  drag_coefficient: 4.002e-8
  rotor_speed_max: 900
controller:
  type: dob_dsc
  gains:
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
  duration: 60
  integrator: rk4
  step: 0.001
  sample_period: 0.001
metrics:
  steady_state_from: 20
  settling_band: 0.05
output:
  trace_period: 0.05
scenarios:
  - name: nominal
    reference:
      type: sinusoids
      x: {terms: [{amplitude: 5, omega_over_pi: 0.1, phase_deg: 90}]}
      y: {terms: [{amplitude: 4, omega_over_pi: 0.1}]}
      z: {terms: [{amplitude: 5, omega_over_pi: 0.016666666666666666}]}
      psi: {offset: 0.7853981633974483}
    initial_state:
      p: [0, -3, 1]
      p_dot: [0, 0, 0]
      q: [0, 0, 0]
      q_dot: [0, 0, 0]
    force_disturbance:
      constant: [2.5, 1.25, 2]
    mass_scale: -1
    torque_disturbance:
      sinusoids:
        - {axis: x, amplitude_Nm: 0.5773502691896258, omega_over_pi: 8}
        - {axis: y, amplitude_Nm: 0.5773502691896258, omega_over_pi: 1}
        - {axis: z, amplitude_Nm: 0.5773502691896258, omega_over_pi: 4, phase_deg: 90}
