#!/usr/bin/env python3
"""Turns the JSON of one benchmark run (`bash setup.sh bench`) into the README's tables and the
scaling figure's data: reads DIR/simulation.json, DIR/tune.json (Google Benchmark) and
DIR/numpy.json (tests/bench/numpy_paper.py); writes DIR/table.md and DIR/scaling_*.dat and
prints the table. Every ratio is between numbers of this one run.

    python3 tests/bench/bench_table.py out/bench
"""
import json
import math
import os
import sys

# A configuration is "accurate" when its steady RMSE is within this of the converged value (the
# Dormand-Prince rtol 1e-8 run on the 1 ms grid): issue 8's 0.1%.
RMSE_REL_TOL = 1e-3


def load(path):
    with open(path) as f:
        return json.load(f)


def runs(doc):
    """name -> benchmark entry (aggregates dropped; times in ms)."""
    out = {}
    for b in doc["benchmarks"]:
        if b.get("run_type") == "aggregate":
            continue
        scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
        b["real_ms"] = b["real_time"] * scale
        b["cpu_ms"] = b["cpu_time"] * scale
        out[b["name"]] = b
    return out


def fmt_ms(ms):
    if ms < 1e-3:
        return "%.0f ns" % (ms * 1e6)
    if ms < 1.0:
        return "%.1f us" % (ms * 1e3)
    if ms < 1000.0:
        return "%.3g ms" % ms
    return "%.3g s" % (ms / 1e3)


def main():
    d = sys.argv[1] if len(sys.argv) > 1 else "out/bench"
    sim = runs(load(os.path.join(d, "simulation.json")))
    tune = runs(load(os.path.join(d, "tune.json")))
    numpy_doc = load(os.path.join(d, "numpy.json"))
    ctx = load(os.path.join(d, "simulation.json"))["context"]
    lines = []
    w = lines.append
    w("Benchmark run of %s on %s (%d x %.0f MHz); Release build; one thread unless stated."
      % (ctx.get("date", "?"), ctx.get("host_name", "?"), ctx.get("num_cpus", 0),
         ctx.get("mhz_per_cpu", 0)))
    w("")
    conv = sim["BM_PaperDopri5/8/1"]["rmse_steady"]
    w("Converged steady RMSE (Dormand-Prince rtol 1e-8, 1 ms grid): %.8g m; 'accurate' = within "
      "%.1f%% of it." % (conv, RMSE_REL_TOL * 100))
    w("")
    w("| configuration | time | RHS evaluations | steady RMSE | accurate | speed-up vs naive C++ |")
    w("|---|---|---|---|---|---|")
    naive = sim["BM_PaperRk4Naive"]["cpu_ms"]
    rhs = sim["BM_RightHandSide"]
    w("| one right-hand side of the 23-state loop | %s | 1 | | | |" % fmt_ms(rhs["cpu_ms"]))

    def row(label, b):
        done = b.get("completed", 1.0) == 1.0
        ok = done and abs(b["rmse_steady"] - conv) <= RMSE_REL_TOL * conv
        if done:
            w("| %s | %s | %d | %.8g | %s | %.1f |" % (
                label, fmt_ms(b["cpu_ms"]), b.get("rhs", 0), b["rmse_steady"],
                "yes" if ok else "no", naive / b["cpu_ms"]))
        else:
            w("| %s | stopped after %d RHS | | unstable: the run stopped | no | |"
              % (label, b.get("rhs", 0)))
        return ok

    largest_ok = None
    for arg in (10, 20, 50, 100, 200, 250, 300):
        b = sim.get("BM_PaperRk4/%d" % arg)
        if b is None:
            continue
        if row("60 s paper run, RK4 %g ms" % (arg / 10), b):
            largest_ok = (arg / 10, b)
    for args, label in (("4/1", "rtol 1e-4, 1 ms grid"), ("4/10", "rtol 1e-4, 10 ms grid"),
                        ("6/1", "rtol 1e-6 (default), 1 ms grid"),
                        ("6/10", "rtol 1e-6 (default), 10 ms grid"),
                        ("8/10", "rtol 1e-8, 10 ms grid"), ("8/1", "rtol 1e-8, 1 ms grid")):
        b = sim.get("BM_PaperDopri5/" + args)
        if b is not None:
            row("60 s paper run, Dormand-Prince " + label, b)
    lfl = sim.get("BM_PaperDopri5PositionRmse")
    if lfl is not None:
        row("60 s paper run, Dormand-Prince rtol 1e-6, 1 ms grid, position RMSE only (SciPy's "
            "work)", lfl)
    w("| 60 s paper run, naive C++ (std::vector, std::function), RK4 1 ms | %s | 240000 | %.8g | "
      "| 1.0 |" % (fmt_ms(naive), sim["BM_PaperRk4Naive"]["rmse_steady"]))
    sp = numpy_doc["solve_ivp_rk45_rtol1e-6"]
    sp_ms = sp["seconds"] * 1e3
    w("| 60 s paper run, NumPy + SciPy solve_ivp RK45 rtol 1e-6, 1 ms grid | %s | %d | %.8g | | "
      "%.3f |" % (fmt_ms(sp_ms), sp["rhs"], sp["rmse_steady"], naive / sp_ms))
    if "rk4_1ms" in numpy_doc:
        r = numpy_doc["rk4_1ms"]
        w("| 60 s paper run, NumPy RK4 loop 1 ms | %s | %d | %.8g | | %.3f |" % (
            fmt_ms(r["seconds"] * 1e3), r["rhs"], r["rmse_steady"], naive / (r["seconds"] * 1e3)))
    w("")
    d61 = sim["BM_PaperDopri5/6/1"]["cpu_ms"]
    w("Ratios (same run): quadtune Dormand-Prince at SciPy's tolerances and grid is %.0f x faster "
      "than solve_ivp with every metric on the grid (%s vs %s)%s; the same RK4 1 ms integration "
      "is %.1f x faster than the naive C++." % (
          sp_ms / d61, fmt_ms(d61), fmt_ms(sp_ms),
          (", %.0f x doing SciPy's work (position RMSE only, %s)"
           % (sp_ms / lfl["cpu_ms"], fmt_ms(lfl["cpu_ms"]))) if lfl else "",
          naive / sim["BM_PaperRk4/10"]["cpu_ms"]))
    if largest_ok:
        h, b = largest_ok
        w("Largest accurate RK4 step: %g ms, %s per 60 s run (%.0f x real time), %.0f x faster "
          "than solve_ivp." % (h, fmt_ms(b["cpu_ms"]), 60e3 / b["cpu_ms"], sp_ms / b["cpu_ms"]))
    w("")
    w("| tuning | result |")
    w("|---|---|")
    w("| one objective evaluation (problems/ha_park_2022_tune.yaml, the paper's gains) | %s |"
      % fmt_ms(tune["BM_ObjectiveEvaluation"]["cpu_ms"]))
    for starts in (2, 4):
        t1 = tune["BM_TuneThroughput/1/%d/real_time" % starts]["evaluations_per_s"]
        t2 = tune["BM_TuneThroughput/2/%d/real_time" % starts]["evaluations_per_s"]
        u2 = tune["BM_TuneThroughput/2/%d/real_time" % starts].get("thread_utilization")
        w("| Tune(), %d starts, 1 / 2 threads | %.1f / %.1f evaluations/s: speed-up %.2f, "
          "parallel efficiency %.0f%%%s |" % (
              starts, t1, t2, t2 / t1, 50 * t2 / t1,
              "; thread utilization on 2 threads %.0f%%" % (100 * u2) if u2 is not None else ""))
    cert = tune.get("BM_SetSampledCertificate/iterations:1/real_time")
    if cert:
        w("| one set-sampled certificate (problems/hover_450_certified.yaml) | %s (%s) |"
          % (fmt_ms(cert["real_ms"]), cert.get("label", "")))
    w("")
    # Scaling data for gnuplot.
    with open(os.path.join(d, "scaling_scenarios.dat"), "w") as f:
        f.write("# scenarios  ms_serial  ms_parallel\n")
        for n in (1, 2, 4):
            s = tune.get("BM_ScalingObjective/%d/60/0/real_time" % n)
            p = tune.get("BM_ScalingObjective/%d/60/1/real_time" % n)
            f.write("%d %.6g %s\n" % (n, s["real_ms"], "%.6g" % p["real_ms"] if p else "NaN"))
    with open(os.path.join(d, "scaling_horizon.dat"), "w") as f:
        f.write("# horizon_s  ms\n")
        for T in (15, 30, 60, 120):
            s = tune["BM_ScalingObjective/1/%d/0/real_time" % T]
            f.write("%d %.6g\n" % (T, s["real_ms"]))
    with open(os.path.join(d, "scaling_gains.dat"), "w") as f:
        f.write("# parameters  evaluations  ms\n")
        for i in range(5):
            s = tune["BM_ScalingGains/%d/iterations:1/real_time" % i]
            f.write("%d %d %.6g\n" % (s["parameters"], s["evaluations"], s["real_ms"]))
    w("| scaling | result |")
    w("|---|---|")
    for n in (1, 2, 4):
        s = tune["BM_ScalingObjective/%d/60/0/real_time" % n]
        p = tune.get("BM_ScalingObjective/%d/60/1/real_time" % n)
        w("| objective, %d scenario(s) x 60 s | %s serial%s |" % (
            n, fmt_ms(s["real_ms"]), (", %s on 2 threads" % fmt_ms(p["real_ms"])) if p else ""))
    for T in (15, 30, 60, 120):
        s = tune["BM_ScalingObjective/1/%d/0/real_time" % T]
        w("| objective, 1 scenario x %d s | %s |" % (T, fmt_ms(s["real_ms"])))
    for i in range(5):
        s = tune["BM_ScalingGains/%d/iterations:1/real_time" % i]
        w("| LN_BOBYQA to xtol 1e-3, %d tuned parameters (20 s horizon) | %d evaluations, %s |"
          % (s["parameters"], s["evaluations"], fmt_ms(s["real_ms"])))
    text = "\n".join(lines) + "\n"
    with open(os.path.join(d, "table.md"), "w") as f:
        f.write(text)
    sys.stdout.write(text)


if __name__ == "__main__":
    main()
