# RB-SMC gains (those of problems/ha_park_2022_rbsmc.yaml): --gains of another controller than a
# problem's tuning section names (tests/integration/assurance_cli_test.cc).
controller:
  type: rb_smc
  gains:
    l1: [3, 3, 3]
    l2: [0.20000000000000001, 0.20000000000000001, 0.20000000000000001]
    eta: [4, 4, 4]
    delta_p: 0.080000000000000002
    c: [20, 20, 20]
    eps: [8, 8, 8]
    k: [20, 20, 20]
    delta_a: 0.10000000000000001
    omega_n: 60
    zeta: 1
  options:
    switching: tanh
    thrust_inversion: attitude_coupled
    attitude_derivatives: filter
