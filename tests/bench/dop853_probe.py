#!/usr/bin/env python3
"""Would a higher-order integrator make the paper run cheaper at our tolerances? Counts the RHS
evaluations of SciPy's RK45 (Dormand-Prince 5(4), our dopri5's method) and DOP853 on the NumPy
transcription of the closed loop (numpy_paper.py) at rtol 1e-4, 1e-6, 1e-8 (atol = rtol/100).
Counts only, no timing (README "Speed"):

    /usr/bin/python3 tests/bench/dop853_probe.py
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from scipy.integrate import solve_ivp  # noqa: E402

import numpy_paper as npp  # noqa: E402

for method in ("RK45", "DOP853"):
    for rtol in (1e-4, 1e-6, 1e-8):
        f = npp.Counted()
        sol = solve_ivp(f, (0.0, 60.0), npp.initial_state(), method=method, rtol=rtol,
                        atol=rtol * 1e-2, max_step=0.05)
        print("%-6s rtol %.0e: %6d RHS evaluations, %5d steps" % (method, rtol, f.n,
                                                                   len(sol.t) - 1), flush=True)
