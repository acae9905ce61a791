#!/usr/bin/env bash
# The speed-up over NumPy/SciPy, measured in interleaved rounds: the VM's speed drifts by tens of
# percent over minutes, so one quadtune run and one SciPy run minutes apart can make a ratio
# either way. Each round runs the quadtune benchmarks (median of 3) and then the SciPy script
# (best of 2) back to back; the README reports every round.
#   bash tests/bench/ratio_rounds.sh [ROUNDS] [OUT_DIR]   (after `bash setup.sh bench`)
set -euo pipefail
rounds="${1:-3}"
out="${2:-out/bench/rounds}"
mkdir -p "$out"
for i in $(seq 1 "$rounds"); do
  ./build/release/tests/bench/quadtune_bench \
      --benchmark_filter='PositionRmse|Dopri5/6/1$|Rk4/200' --benchmark_repetitions=3 \
      --benchmark_report_aggregates_only=true --benchmark_format=json > "$out/quadtune_$i.json"
  /usr/bin/python3 tests/bench/numpy_paper.py --repetitions 2 > "$out/numpy_$i.json"
done
/usr/bin/python3 - "$out" "$rounds" <<'EOF'
import json, sys
out, rounds = sys.argv[1], int(sys.argv[2])
names = (("BM_PaperDopri5PositionRmse_median", "Dormand-Prince, SciPy's work (position RMSE)"),
         ("BM_PaperDopri5/6/1_median", "Dormand-Prince, every metric on the 1 ms grid"),
         ("BM_PaperRk4/200_median", "RK4 20 ms (largest accurate step)"))
print("| round | solve_ivp | " + " | ".join(label for _, label in names) + " |")
print("|---|---|" + "---|" * len(names))
for i in range(1, rounds + 1):
    c = json.load(open("%s/quadtune_%d.json" % (out, i)))
    p = json.load(open("%s/numpy_%d.json" % (out, i)))
    m = {b["name"]: b for b in c["benchmarks"]}
    sp = p["solve_ivp_rk45_rtol1e-6"]["seconds"] * 1e3
    cells = []
    for name, _ in names:
        ms = m[name]["cpu_time"]  # time_unit is ms for these benchmarks
        cells.append("%.3g ms: %.0fx" % (ms, sp / ms))
    print("| %d | %.3g s | %s |" % (i, sp / 1e3, " | ".join(cells)))
EOF
