#!/usr/bin/python3
"""Peer benchmark of the tuner: quadtune's default search against CMA-ES with IPOP restarts
(python3-cmaes) and Optuna's TPE (python3-optuna) over the same objective and box.

Every method minimises the objective `quadtune tune` minimises, in the unit box [0, 1]^n of the
problem's search space (log scales included), from the problem's gains:
- quadtune: `quadtune tune PROBLEM --budget B --seed S --threads 1` (its default search when the
  problem has no stages); the best feasible cost of tune.json.
- peers: points go through `quadtune evaluate PROBLEM --threads 1` (the same objective function
  in the same process layout). They see f = cost when feasible, else 1e3 + violation (a penalty
  above every feasible cost, graded by the hard-goal violation); the result is the best
  feasible cost among their first B evaluations. Both peers start at the problem's gains
  (CMA-ES: the first mean; TPE: the first trial) as quadtune does. CMA-ES and TPE are anytime
  methods (their path does not depend on the budget), so one run of max(B) evaluations gives
  every budget; quadtune's path does depend on the budget, so it runs once per budget.

CPU time: the objective's (the evaluate or tune child processes, user + system) and the peer's
own (this process, the sampler's work). Output: JSON with every run and a Markdown table of the
median and worst best-cost per method and budget (worst = inf when a seed found nothing
feasible).

    /usr/bin/python3 tests/bench/peer_bench.py --quadtune build/release/src/cli/quadtune \\
        --problem problems/quad_450.yaml --problem problems/crazyflie_2x.yaml \\
        --budgets 200 500 1000 --seeds 1 2 3 4 5 --out reports/bench/peers
"""
import argparse
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import re

import numpy as np

PENALTY = 1e3


def child_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def self_cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


class Objective:
    """`quadtune evaluate` as a function of u; keeps the best feasible cost per prefix."""

    def __init__(self, quadtune, problem):
        self.p = subprocess.Popen([quadtune, "evaluate", problem, "--threads", "1"],
                                  stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1)
        head = json.loads(self.p.stdout.readline())
        self.n = head["n"]
        self.u0 = np.array(head["u0"])
        self.best = math.inf
        self.trace = []  # best feasible cost after each evaluation

    def __call__(self, u):
        self.p.stdin.write(" ".join(repr(float(min(1.0, max(0.0, v)))) for v in u) + "\n")
        r = json.loads(self.p.stdout.readline())
        cost = r["cost"] if r["cost"] is not None else math.inf
        if r["feasible"] and cost < self.best:
            self.best = cost
        self.trace.append(self.best)
        if r["feasible"]:
            return cost
        v = r["violation"] if r["violation"] is not None else 1e9
        return PENALTY + min(v, 1e9)

    def close(self):
        self.p.stdin.close()
        self.p.wait()


def run_cmaes(obj, budget, seed):
    from cmaes import CMA
    rng = np.random.default_rng(seed)
    bounds = np.array([[0.0, 1.0]] * obj.n)
    mean, popsize = obj.u0.copy(), None
    while len(obj.trace) < budget:
        opt = CMA(mean=mean, sigma=0.3, bounds=bounds, seed=int(rng.integers(2**31)),
                  population_size=popsize)
        while len(obj.trace) < budget and not opt.should_stop():
            sols = []
            for _ in range(opt.population_size):
                if len(obj.trace) >= budget:
                    break
                x = opt.ask()
                sols.append((x, obj(x)))
            if len(sols) < opt.population_size:
                break
            opt.tell(sols)
        popsize = opt.population_size * 2  # IPOP
        mean = rng.uniform(0.0, 1.0, obj.n)


def run_tpe(obj, budget, seed):
    import optuna
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(sampler=optuna.samplers.TPESampler(seed=seed))
    study.enqueue_trial({f"u{i}": float(v) for i, v in enumerate(obj.u0)})

    def f(trial):
        return obj([trial.suggest_float(f"u{i}", 0.0, 1.0) for i in range(obj.n)])

    study.optimize(f, n_trials=budget)


def run_peer(method, quadtune, problem, budgets, seed):
    obj = Objective(quadtune, problem)
    c0, s0, t0 = child_cpu(), self_cpu(), time.monotonic()
    (run_cmaes if method == "cmaes" else run_tpe)(obj, max(budgets), seed)
    obj.close()
    c1, s1, t1 = child_cpu(), self_cpu(), time.monotonic()
    out = []
    for b in budgets:
        out.append({"method": method, "budget": b, "seed": seed, "evaluations": min(b, len(obj.trace)),
                    "best_cost": obj.trace[min(b, len(obj.trace)) - 1],
                    # CPU of the whole max(budget) run, split per budget in proportion.
                    "cpu_objective_s": (c1 - c0) * b / max(budgets),
                    "cpu_optimizer_s": (s1 - s0) * b / max(budgets),
                    "wall_s": (t1 - t0) * b / max(budgets)})
    return out


def run_quadtune(quadtune, problem, budget, seed):
    with tempfile.TemporaryDirectory() as d:
        c0, t0 = child_cpu(), time.monotonic()
        subprocess.run([quadtune, "tune", problem, "--budget", str(budget), "--seed", str(seed),
                        "--threads", "1", "--out", d + "/run", "--quiet", "--no-report"],
                       check=False, stdout=subprocess.DEVNULL)
        c1, t1 = child_cpu(), time.monotonic()
        with open(d + "/run/tune.json") as f:
            t = json.load(f)
    best = t["best_cost"] if (t["feasible"] and t["best_cost"] is not None) else math.inf
    # tune's CPU includes its post-run work (the tuned and initial gains re-evaluated, verify).
    return {"method": "quadtune", "budget": budget, "seed": seed, "evaluations": t["evaluations"],
            "best_cost": best, "cpu_objective_s": c1 - c0, "cpu_optimizer_s": 0.0, "wall_s": t1 - t0}


def without_stages(problem, tmpdir):
    """A copy of `problem` whose tuning section has no stages list, so that `tune` runs its
    default search. The files of problems/ write the list as `  stages:` followed by
    `    - {...}` lines; anything else is refused rather than guessed."""
    text = open(problem).read()
    new, count = re.subn(r"(?m)^  stages:[^\n]*\n(?:    - [^\n]*\n)+", "", text)
    if count > 1:
        sys.exit(f"{problem}: more than one stages list")
    path = os.path.join(tmpdir, os.path.basename(problem))
    with open(path, "w") as f:
        f.write(new)
    return path


def fmt(v):
    return "inf" if not math.isfinite(v) else f"{v:.4f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quadtune", required=True)
    ap.add_argument("--problem", action="append", required=True)
    ap.add_argument("--budgets", type=int, nargs="+", default=[200, 500, 1000])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    ap.add_argument("--methods", nargs="+", default=["quadtune", "cmaes", "tpe"])
    ap.add_argument("--out", required=True, help="path prefix: writes PREFIX.json and PREFIX.md")
    ap.add_argument("--merge", nargs="+", default=[],
                    help="instead of running: the runs of these earlier outputs (PREFIX.json), "
                         "later files replacing a (problem, method, budget, seed) of earlier ones")
    a = ap.parse_args()
    runs = []
    if a.merge:
        keyed = {}
        for path in a.merge:
            with open(path) as f:
                for r in json.load(f)["runs"]:
                    if r["best_cost"] is None:
                        r["best_cost"] = math.inf
                    keyed[(r["problem"], r["method"], r["budget"], r["seed"])] = r
        runs = list(keyed.values())
        a.problem = []
        a.methods = list(dict.fromkeys(r["method"] for r in runs))
        a.budgets = sorted({r["budget"] for r in runs})
        a.seeds = sorted({r["seed"] for r in runs})
    tmpdir = tempfile.mkdtemp(prefix="quadtune_peers_")
    for problem in [without_stages(p, tmpdir) for p in a.problem]:
        for seed in a.seeds:
            for m in a.methods:
                if m == "quadtune":
                    got = [run_quadtune(a.quadtune, problem, b, seed) for b in a.budgets]
                else:
                    got = run_peer(m, a.quadtune, problem, a.budgets, seed)
                for r in got:
                    r["problem"] = os.path.basename(problem)
                    runs.append(r)
                    print(f"{r['problem']} {m} B={r['budget']} seed={seed}: {fmt(r['best_cost'])} "
                          f"({r['cpu_objective_s'] + r['cpu_optimizer_s']:.1f} s CPU)", file=sys.stderr, flush=True)
    lines = ["| problem | budget | method | median | worst | CPU per run [s] (objective + optimiser) |",
             "|---|---|---|---|---|---|"]
    summary = []
    for problem in dict.fromkeys(r["problem"] for r in runs):
        for b in a.budgets:
            for m in a.methods:
                rs = [r for r in runs if r["problem"] == problem and r["budget"] == b and r["method"] == m]
                if not rs:
                    continue
                costs = [r["best_cost"] for r in rs]
                med, worst = statistics.median(costs), max(costs)
                cpu_o = statistics.mean(r["cpu_objective_s"] for r in rs)
                cpu_p = statistics.mean(r["cpu_optimizer_s"] for r in rs)
                summary.append({"problem": problem, "budget": b, "method": m, "median": med,
                                "worst": worst, "seeds": len(rs), "cpu_objective_s": cpu_o,
                                "cpu_optimizer_s": cpu_p})
                lines.append(f"| {problem} | {b} | {m} | {fmt(med)} | {fmt(worst)} | {cpu_o:.1f} + {cpu_p:.1f} |")
    def finite(v):  # JSON has no infinity: nothing feasible is null
        if isinstance(v, float) and not math.isfinite(v):
            return None
        if isinstance(v, dict):
            return {k: finite(x) for k, x in v.items()}
        if isinstance(v, list):
            return [finite(x) for x in v]
        return v

    with open(a.out + ".json", "w") as f:
        json.dump(finite({"seeds": a.seeds, "budgets": a.budgets, "penalty": PENALTY,
                          "summary": summary, "runs": runs}), f, indent=1)
    with open(a.out + ".md", "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
