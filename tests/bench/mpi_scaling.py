#!/usr/bin/env python3
"""Table, Amdahl projection and figure of tests/bench/mpi_scaling.sh's runs (issue 20).

    python3 tests/bench/mpi_scaling.py OUTDIR REPORTDIR

Reads OUTDIR/runs.tsv; writes REPORTDIR/scaling.md, scaling.json and scaling.svg (gnuplot).

The model, with every term measured on this machine:
  T(R) = S + ceil(N / R) * t + C(R)
  S      fixed part: the whole plain run minus its guarantee time (start-up, loading the
         problem, the worst member's traces, writing the run directory), plus mpirun's launch
         (measured with /bin/true; its teardown after a non-zero exit is reported apart);
  t      one member's simulation (the plain run's member loop / N);
  C(R)   the one gather: measured at 2 ranks over shared memory; projected as a
         recursive-doubling Allgather, log2(R) latency steps plus the bytes, with a network's
         alpha = 5 us per step and beta = 1 / (10 GB/s) (the measured shared-memory gather is
         far below both, so the projection does not lean on it).
ceil(N / R) is the granularity: with fewer members than ranks no rank can have less than one.
"""
import json
import math
import os
import statistics
import subprocess
import sys

ALPHA_S = 5e-6       # network latency per message step [s]: a typical InfiniBand/RoCE MPI
BETA_S_PER_B = 1e-10  # 1 / (10 GB/s)


def main() -> int:
    out, report = sys.argv[1], sys.argv[2]
    os.makedirs(report, exist_ok=True)
    rows = []
    with open(os.path.join(out, "runs.tsv")) as f:
        head = f.readline().strip().split("\t")
        for line in f:
            rows.append(dict(zip(head, line.rstrip("\n").split("\t"))))
    cores = int(open(os.path.join(out, "cores.txt")).read().strip())

    def med(ranks, key):
        vals = [float(r[key]) for r in rows if r["ranks"] == ranks and r[key] not in ("", None)]
        return statistics.median(vals) if vals else None

    n = int(rows[0]["members"])
    launch = {}
    with open(os.path.join(out, "mpirun.tsv")) as f:
        f.readline()
        for line in f:
            r, _, t, fl = line.split()
            launch.setdefault(int(r), []).append((float(t), float(fl)))
    launch_s = {r: statistics.median(t for t, _ in v) for r, v in launch.items()}
    teardown_s = {r: statistics.median(fl for _, fl in v) - launch_s[r] for r, v in launch.items()}
    plain_wall, plain_loop = med("plain", "wall_s"), med("plain", "loop_s")
    t_member = plain_loop / n
    serial = plain_wall - plain_loop  # loading, draws' bookkeeping, traces, writing
    measured = []
    for ranks in ("1", "2", "4"):
        loop = med(ranks, "loop_s")
        measured.append({
            "ranks": int(ranks), "job_wall_s": med(ranks, "wall_s"), "guarantee_s": loop,
            "speedup": plain_loop / loop, "block_s": med(ranks, "block_s"),
            "wait_s": med(ranks, "wait_s"), "gather_s": med(ranks, "gather_s"),
            "gather_bytes": int(float(med(ranks, "gather_bytes"))) if med(ranks, "gather_bytes") else 0,
            "mpirun_launch_s": launch_s[int(ranks)], "mpirun_nonzero_teardown_s": teardown_s[int(ranks)],
        })
    m2 = next(m for m in measured if m["ranks"] == 2)
    bytes_ = m2["gather_bytes"]
    fixed = serial + statistics.median(launch_s.values())  # every job pays these once

    def model(r, n_members):
        c = 0.0
        if r > 1:
            c = math.ceil(math.log2(r)) * ALPHA_S + bytes_ / n * n_members * BETA_S_PER_B
        return fixed + math.ceil(n_members / r) * t_member + c

    projection = []
    for n_members in (n, 20700):
        t1 = model(1, n_members)
        for r in (1, 2, 4, 64, 128, 256, 512):
            tr = model(r, n_members)
            projection.append({"members": n_members, "ranks": r, "wall_s": tr, "speedup": t1 / tr,
                               "efficiency": t1 / tr / r})
    serial_share = fixed / model(1, n)
    ratio = (plain_loop / 2) / m2["gather_s"] if m2["gather_s"] else None
    result = {
        "members": n, "cores": cores, "t_member_s": t_member, "serial_s": serial,
        "plain_wall_s": plain_wall, "plain_loop_s": plain_loop, "gather_bytes": bytes_,
        "compute_to_communication_at_2": ratio, "serial_share": serial_share,
        "amdahl_limit": 1.0 / serial_share, "alpha_s": ALPHA_S, "beta_s_per_byte": BETA_S_PER_B,
        "measured": measured, "projection": projection,
    }
    with open(os.path.join(report, "scaling.json"), "w") as f:
        json.dump(result, f, indent=2)
        f.write("\n")

    def f(v, fmt):
        return "" if v is None else format(v, fmt)

    reps = len([r for r in rows if r["ranks"] == "plain"])
    md = []
    md.append("# The class guarantee under MPI: measured at 1, 2 and 4 ranks, projected to 512\n")
    md.append(f"Made by `bash tests/bench/mpi_scaling.sh` and `python3 tests/bench/mpi_scaling.py` on "
              f"this project's {cores}-core machine with the `mpi` preset's build (Release): "
              f"problems/quad_450_envelope.yaml at --epsilon 0.05 ({n} members), one thread per rank, "
              f"medians of {reps} interleaved repetitions. Every run gave the plain run's "
              f"guarantee.json, timings aside (the script checks 4 ranks against it).\n")
    md.append("| ranks | guarantee (draws, members, gather) [s] | speed-up | rank 0's block [s] | "
              "wait for the slowest [s] | gather [s] | bytes gathered | whole job, outside [s] |")
    md.append("|---|---|---|---|---|---|---|---|")
    md.append(f"| plain (no mpirun) | {plain_loop:.3f} | 1 | | | | | {plain_wall:.3f} |")
    for m in measured:
        md.append(f"| {m['ranks']} | {m['guarantee_s']:.3f} | {m['speedup']:.2f} | {f(m['block_s'], '.3f')} | "
                  f"{f(m['wait_s'], '.4f')} | {f(m['gather_s'], '.2e')} | {m['gather_bytes'] or ''} | "
                  f"{m['job_wall_s']:.3f} |")
    md.append("")
    md.append("What it shows and what it cannot:")
    md.append(f"- 2 ranks on {cores} cores split the member loop: speed-up "
              f"{m2['speedup']:.2f} of the guarantee's own time. 4 ranks oversubscribe the cores: "
              f"they show the same bytes and that nothing breaks, not a speed-up (4 processes on "
              f"{cores} cores; the wait for the slowest block is the scheduler's doing).")
    md.append(f"- mpirun itself: launching a job of trivial processes takes "
              f"{statistics.median(launch_s.values()):.3f} s; when a process exits non-zero it "
              f"tears the job down for about {statistics.median(teardown_s.values()):.1f} s more. "
              f"This guarantee is not established for the shipped gains (exit 1), so every MPI "
              f"job above pays that teardown in its outside time; a job whose statement holds "
              f"(exit 0) does not.")
    md.append(f"- One member is {t_member * 1e3:.1f} ms; the rest of the plain run (start-up, "
              f"loading, the worst member's traces, writing) is {serial:.3f} s.")
    if ratio:
        md.append(f"- The work per message: each rank's whole block ({plain_loop / 2:.2f} s of "
                  f"simulation at 2 ranks) ends in one gather of {bytes_} bytes, which took "
                  f"{m2['gather_s'] * 1e6:.0f} us over shared memory: compute to communication "
                  f"{ratio:.1e}.")
    md.append(f"- Serial share of a 1-rank job (start-up, loading and writing, mpirun's launch): "
              f"{serial_share:.2%}; Amdahl's limit for this problem is {1 / serial_share:.0f}x.\n")
    md.append("Projection (tests/bench/mpi_scaling.py: the measured fixed part and member time, "
              f"granularity ceil(N / R), and a network gather of log2(R) x {ALPHA_S * 1e6:.0f} us "
              "+ bytes / 10 GB/s; mpirun's non-zero-exit teardown left out):\n")
    md.append("| members | ranks | projected wall [s] | speed-up | efficiency |")
    md.append("|---|---|---|---|---|")
    for p in projection:
        md.append(f"| {p['members']} | {p['ranks']} | {p['wall_s']:.3f} | {p['speedup']:.1f} | "
                  f"{p['efficiency']:.0%} |")
    md.append("")
    md.append(f"With {n} members, 512 ranks leave each rank {math.ceil(n / 512)} member: the fixed "
              f"part and the granularity set the limit, not the network. The 20 700-member "
              f"guarantee (a share of 0.1% at confidence 1 - 1e-9) keeps {math.ceil(20700 / 512)} "
              f"members per rank at 512 ranks. Not in the model, and not measurable here: "
              f"starting 512 processes (srun's launch grows with the job), every rank reading the "
              f"problem from a shared file system, and nodes slower than this one.\n")
    def read_tsv(path):
        with open(path) as f:
            head = f.readline().strip().split("\t")
            return [dict(zip(head, line.rstrip("\n").split("\t"))) for line in f]

    tune_path, verify_path = os.path.join(out, "tune.tsv"), os.path.join(out, "verify.tsv")
    if os.path.exists(tune_path) and os.path.exists(verify_path):
        trows = read_tsv(tune_path) + [dict(r, what="verify") for r in read_tsv(verify_path)]
        md.append("## Tuning and verification under MPI\n")
        md.append("Wall time from outside (medians), one thread per rank:\n"
                  "- default search: problems/quad_450.yaml at --budget 200. Each CMA-ES generation "
                  "is split over the ranks. The minimax stage that follows evaluates one point at a "
                  "time on one scenario, so nothing in it can be split, and every rank runs it alike.\n"
                  "- robust tuning: problems/quad_450_envelope.yaml at --budget 60 (3 rounds of tune "
                  "and stress). Each evaluation runs the nominal scenarios and 4 members' (10 to 14 "
                  "runs), and they are split over the ranks. The stress searches between rounds run "
                  "members of 2 scenarios, which split 2 ways.\n"
                  "- verify: problems/hover_450_practical.yaml, Theorem 1 on set-sampled evidence. "
                  "The refutation runs, samples and local maximisations are split over the ranks.\n")
        md.append("A run that exits non-zero (an infeasible tune, a verify that does not certify) "
                  f"pays mpirun's teardown of about {statistics.median(teardown_s.values()):.1f} s "
                  "under mpirun (see above). The last column takes it out, with the median teardown "
                  "measured at that rank count.\n")
        md.append("| work | plain | 1 rank | 2 ranks | 4 ranks (oversubscribed) | speed-up at 2 ranks | same, teardown removed | 2 ranks against 1 |")
        md.append("|---|---|---|---|---|---|---|---|")
        result["tuning"] = {}
        labels = (("default", "default search, 200 evaluations"),
                  ("robust", "robust tuning, 4 members, 3 rounds"),
                  ("verify", "verify, set-sampled"))
        for what, label in labels:
            cells, exits = {}, {}
            for ranks in ("plain", "1", "2", "4"):
                rs = [r for r in trows if r["what"] == what and r["ranks"] == ranks]
                cells[ranks] = statistics.median(float(r["wall_s"]) for r in rs) if rs else float("nan")
                exits[ranks] = sorted({r.get("exit", "") for r in rs})
            nonzero2 = any(e not in ("0", "") for e in exits["2"])
            corrected = cells["2"] - (teardown_s[2] if nonzero2 else 0.0)
            result["tuning"][what] = {"wall_s": cells, "exit": exits,
                                      "speedup_2": cells["plain"] / cells["2"],
                                      "speedup_2_without_teardown": cells["plain"] / corrected}
            md.append(f"| {label} | {cells['plain']:.2f} s | {cells['1']:.2f} s | {cells['2']:.2f} s | "
                      f"{cells['4']:.2f} s | {cells['plain'] / cells['2']:.2f} | "
                      f"{cells['plain'] / corrected:.2f}{' (exit ' + ','.join(exits['2']) + ')' if nonzero2 else ''} | "
                      f"{cells['1'] / cells['2']:.2f} |")
        md.append("")
        md.append("Every run above gave the plain run's tune.json or certificate.json, timings "
                  "aside. The script checks this at 2 and 4 ranks.\n")
        md.append("A job of 1 rank can beat the plain process: mpirun binds each rank to a core, "
                  "and the plain process is not bound. The last column compares like with like.\n")
        sim_path = os.path.join(out, "simulate_robust", "metrics.json")
        if os.path.exists(sim_path):
            with open(sim_path) as f:
                sim = json.load(f)
            runs = sim["scenarios"] if isinstance(sim, dict) and "scenarios" in sim else [sim]
            costs = [(r["scenario"], int(r["rhs_evaluations"])) for r in runs]
            lo, hi = min(c for _, c in costs), max(c for _, c in costs)
            result["robust_scenario_rhs_evaluations"] = dict(costs)
            md.append("Verify's one scenario is a single run, which cannot be split, and neither "
                      "can its loading and writing; the rest of its shortfall is mpirun's teardown "
                      "(the column without it). Robust tuning stays below 2x at 2 ranks because the "
                      "work is split by count, and the runs differ in cost. One run of each of the robust "
                      "problem's scenarios takes "
                      + ", ".join(f"{c} ({n})" for n, c in costs)
                      + f" right-hand-side evaluations: the noisy one costs {hi / lo:.1f}x the "
                      "clean one. Split 2 ways, a stress member's 2 scenarios give at most "
                      f"{(hi + lo) / hi:.2f}x. On top of that, rank 0 alone verifies the tuned gains "
                      "after the search. A split weighted by each run's cost (its right-hand-side "
                      "evaluations at the previous evaluation, the same on every rank) would "
                      "recover part of this. It is not built.\n")
        with open(os.path.join(report, "scaling.json"), "w") as f:
            json.dump(result, f, indent=2)
            f.write("\n")
    md.append("![Speed-up of the guarantee over ranks: measured at 1, 2 and 4, projected to 512]"
              "(scaling.svg)\n")
    with open(os.path.join(report, "scaling.md"), "w") as f:
        f.write("\n".join(md))

    data = os.path.join(report, "scaling.dat")
    with open(data, "w") as f:
        for members in (n, 20700):
            for p in projection:
                if p["members"] == members:
                    f.write(f"{p['ranks']} {p['speedup']}\n")
            f.write("\n\n")
        for m in measured:
            f.write(f"{m['ranks']} {m['speedup']}\n")
    gp = f"""set terminal svg size 640,420 font 'sans,11'
set output '{os.path.join(report, 'scaling.svg')}'
set logscale xy 2
set xlabel 'ranks'
set ylabel "speed-up of the guarantee's own time"
set key left top
set grid
plot '{data}' index 0 with linespoints title 'projected ({n} members)', \\
     '{data}' index 1 with linespoints title 'projected (20 700 members)', \\
     '{data}' index 2 with points pt 7 ps 1.3 title 'measured ({cores} cores; 4 ranks oversubscribed)', \\
     x with lines dt 2 title 'ideal'
"""
    subprocess.run(["gnuplot"], input=gp, text=True, check=True)
    os.remove(data)
    print(f"mpi_scaling.py: wrote {report}/scaling.md, scaling.json, scaling.svg")
    return 0


if __name__ == "__main__":
    sys.exit(main())
