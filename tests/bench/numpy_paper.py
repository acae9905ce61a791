#!/usr/bin/env python3
"""The paper problem's 60 s closed loop written the direct NumPy/SciPy way (issue 8's plain
reference point): the 23-state right-hand side of equations.md as a Python function on NumPy
arrays, integrated by scipy.integrate.solve_ivp (RK45 = Dormand-Prince 5(4), the method of our
dopri5) at our default tolerances (rtol 1e-6, atol 1e-8) with the state sampled every 1 ms for
the steady RMSE, and by a plain RK4 loop at 1 ms. It is a third transcription of the law
(after src/ and tests/bench/naive_closed_loop.h); the table command checks that the RMSEs agree.

    /usr/bin/python3 tests/bench/numpy_paper.py [--repetitions N] [--rk4] > numpy.json

Prints one JSON object: per configuration the best wall time of N repetitions [s], the RHS
evaluations and the steady RMSE. Needs Debian's python3-numpy and python3-scipy
(`bash setup.sh bench` installs them).
"""
import argparse
import json
import math
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

PI = math.pi
M, G = 4.34, 9.8
J = np.array([0.082, 0.0845, 0.1377])
K1, K2, K3, L1, L2, GP, G1, G2, EPS2 = 3.0, 5.0, 5.0, 10.0, 10.0, 1.0, 0.01, 0.01, 0.5
W = np.array([PI / 10, PI / 10, PI / 60])
A = np.array([5.0, 4.0, 5.0])
PH = np.array([PI / 2, 0.0, 0.0])
D = np.array([2.5, 1.25, 2.0])
GVEC = np.array([0.0, 0.0, G])
PSI_R = PI / 4


def ref(t, n):
    """n-th derivative of p_r (Section 4): 5 cos(pi t/10), 4 sin(pi t/10), 5 sin(pi t/60)."""
    return A * W**n * np.sin(W * t + PH + n * PI / 2)


def tau_d(t):
    k = 1.0 / math.sqrt(3.0)
    return np.array([math.sin(8 * PI * t), math.sin(PI * t), math.cos(4 * PI * t)]) * k / J


def law(t, x):
    """DOB-DSC (equations.md): the command and the signals the filters and observers need."""
    p, v, q, w = x[0:3], x[3:6], x[6:9], x[9:12]
    ab1, ab2, rho1, rho2 = x[12:14], x[14:17], x[17:20], x[20:23]
    phi, th, psi = q
    ep, epd = p - ref(t, 0), v - ref(t, 1)
    s = epd + GP * ep
    cps, sps = math.cos(psi), math.sin(psi)
    e1 = np.array([cps * s[0] + sps * s[1], sps * s[0] - cps * s[1], s[2]])
    dh = rho1 + L1 * v
    th_hat = rho2 + L2 * w
    acc = GP * epd - ref(t, 2)
    f11 = cps * acc[0] + sps * acc[1]
    f12 = sps * acc[0] - cps * acc[1]
    f13 = -G + acc[2]
    eps1 = -K1 * e1[2] - f13 - dh[2]
    zeta = eps1 if eps1 != 0 else EPS2
    pb, tb = math.tan(phi), math.tan(th)
    sp, st = math.sqrt(1 + pb * pb), math.sqrt(1 + tb * tb)
    F = M * zeta * st * sp
    a1 = np.array([(-K1 * e1[1] - f12 - dh[0] * sps + dh[1] * cps) / (zeta * st),
                   (-K1 * e1[0] - f11 - dh[0] * cps - dh[1] * sps) / zeta])
    w1 = ab1 - a1
    e2 = np.array([pb - ab1[0], tb - ab1[1], psi - PSI_R])
    Y = np.array([1 / math.cos(phi) ** 2, 1 / math.cos(th) ** 2, 1.0])
    ft = np.array([w1[0] / G1, w1[1] / G1, 0.0])
    cp = np.array([e1[1] * zeta * st, e1[0] * zeta, 0.0])
    a2 = (-K2 * e2 - ft - cp) / Y
    w2 = ab2 - a2
    e3 = w - ab2
    C = np.array([(J[1] - J[2]) * w[1] * w[2], (J[2] - J[0]) * w[0] * w[2],
                  (J[0] - J[1]) * w[0] * w[1]])
    tau = J * (-K3 * e3 - th_hat - w2 / G2 - Y * e2) - C
    return F, tau, a1, a2, dh, th_hat, e1, e3, C


def rhs(t, x):
    F, tau, a1, a2, dh, th_hat, e1, e3, C = law(t, x)
    phi, th, psi = x[6:9]
    cps, sps = math.cos(psi), math.sin(psi)
    R = np.array([cps * math.sin(th) * math.cos(phi) + sps * math.sin(phi),
                  sps * math.sin(th) * math.cos(phi) - cps * math.sin(phi),
                  math.cos(th) * math.cos(phi)])
    dx = np.empty(23)
    dx[0:3] = x[3:6]
    dx[3:6] = R * F / M + D - GVEC
    dx[6:9] = x[9:12]
    dx[9:12] = (C + tau) / J + tau_d(t)
    dx[12:14] = (a1 - x[12:14]) / G1
    dx[14:17] = (a2 - x[14:17]) / G2
    rot_e1 = np.array([cps * e1[0] + sps * e1[1], sps * e1[0] - cps * e1[1], e1[2]])
    dx[17:20] = L1 * (GVEC - R * F / M - dh) + rot_e1
    dx[20:23] = -L2 * ((tau + C) / J + th_hat) + e3
    return dx


def initial_state():
    x = np.zeros(23)
    x[1], x[2] = -3.0, 1.0
    _, _, a1, _, _, _, _, _, _ = law(0.0, x)
    x[12:14] = a1
    _, _, _, a2, _, _, _, _, _ = law(0.0, x)
    x[14:17] = a2
    return x


def steady_rmse(ts, ps):
    keep = ts >= 20.0 - 1e-9
    err = ps[:, keep] - np.stack([ref(t, 0) for t in ts[keep]], axis=1)
    return float(np.sqrt(np.mean(np.sum(err**2, axis=0))))


class Counted:
    def __init__(self):
        self.n = 0

    def __call__(self, t, x):
        self.n += 1
        return rhs(t, x)


def run_solve_ivp():
    f = Counted()
    ts = np.round(np.arange(0, 60001) * 1e-3, 12)
    sol = solve_ivp(f, (0.0, 60.0), initial_state(), method="RK45", rtol=1e-6, atol=1e-8,
                    t_eval=ts, max_step=0.05)
    if not sol.success:
        raise RuntimeError(sol.message)
    return f.n, steady_rmse(sol.t, sol.y[0:3])


def run_rk4(h=1e-3):
    n = int(round(60.0 / h))
    x = initial_state()
    ps = np.empty((3, n + 1))
    ps[:, 0] = x[0:3]
    for k in range(n):
        t = k * h
        k1 = rhs(t, x)
        k2 = rhs(t + h / 2, x + h / 2 * k1)
        k3 = rhs(t + h / 2, x + h / 2 * k2)
        k4 = rhs(t + h, x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        ps[:, k + 1] = x[0:3]
    return 4 * n, steady_rmse(np.arange(n + 1) * h, ps)


def timed(fn, repetitions):
    best, out = math.inf, None
    for _ in range(repetitions):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return {"seconds": best, "rhs": out[0], "rmse_steady": out[1], "repetitions": repetitions}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repetitions", type=int, default=1)
    ap.add_argument("--rk4", action="store_true", help="also the plain RK4 loop at 1 ms (~1 min)")
    a = ap.parse_args()
    out = {"numpy": np.__version__, "scipy": __import__("scipy").__version__,
           "python": sys.version.split()[0],
           "solve_ivp_rk45_rtol1e-6": timed(run_solve_ivp, a.repetitions)}
    if a.rk4:
        out["rk4_1ms"] = timed(run_rk4, a.repetitions)
    json.dump(out, sys.stdout, indent=2)
    print()


if __name__ == "__main__":
    main()
