# Bad-input case (a gains file for --gains): controller.gains.K3[0] < 0
controller:
  type: dob_dsc
  gains:
    K1: [3, 3, 3]
    K2: [5, 5, 5]
    K3: [-5, 5, 5]
    L1: [10, 10, 10]
    L2: [10, 10, 10]
    Gamma_p: [1, 1, 1]
    Gamma1: [0.01, 0.01]
    Gamma2: [0.01, 0.01, 0.01]
    eps2: 0.5
