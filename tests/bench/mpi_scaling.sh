#!/usr/bin/env bash
# The class guarantee under mpirun at 1, 2 and 4 ranks (issue 20; docs/cluster.md): wall time
# from outside, rank 0's block, wait and gather times from quadtune's own report, the bytes of
# the one message, and the plain (non-MPI-launched) run beside them; tuning (the default
# search, robust tuning) and verify the same way, from outside; then
# tests/bench/mpi_scaling.py makes the table, the projection and the figure.
#
#   bash tests/bench/mpi_scaling.sh BIN PROBLEM OUTDIR [EPSILON] [REPETITIONS]
#
# BIN: a quadtune built with QUADTUNE_MPI=ON (preset mpi: build/mpi/src/cli/quadtune).
# Each configuration runs REPETITIONS times (default 3), interleaved, so that drift of the
# machine's speed falls on all of them alike; the table takes medians.
set -euo pipefail
bin=$1 problem=$2 out=$3 epsilon=${4:-0.05} reps=${5:-3}
mpirun=${MPIEXEC:-mpirun}
mkdir -p "$out"
log="$out/runs.tsv"
printf 'ranks\trep\twall_s\tblock_s\twait_s\tgather_s\tgather_bytes\tmembers\tloop_s\n' > "$log"
for rep in $(seq 1 "$reps"); do
  for ranks in plain 1 2 4; do
    dir="$out/run_$ranks"
    if [ "$ranks" = plain ]; then cmd=("$bin"); else
      cmd=("$mpirun" --allow-run-as-root --oversubscribe -np "$ranks" "$bin"); fi
    t0=$(date +%s.%N)
    set +e
    "${cmd[@]}" guarantee "$problem" --epsilon "$epsilon" --threads 1 --no-report --force \
        --out "$dir" > "$out/stdout_$ranks.txt" 2> "$out/stderr_$ranks.txt"
    rc=$?
    set -e
    t1=$(date +%s.%N)
    [ $rc -le 1 ] || { echo "mpi_scaling.sh: $ranks ranks failed (exit $rc)" >&2; cat "$out/stderr_$ranks.txt" >&2; exit 1; }
    line=$(grep -o "MPI: rank 0's block of members [0-9.e+-]* s, wait for the slowest block [0-9.e+-]* s, gather of all outcomes [0-9.e+-]* s ([0-9]* bytes)" "$out/stdout_$ranks.txt" || true)
    read -r block wait gather bytes < <(echo "$line" | awk '{print $7, $14, $20, substr($22, 2)}' | sed 's/ $//')
    members=$(grep -o ': [0-9]* members,' "$out/stdout_$ranks.txt" | head -1 | tr -dc 0-9)
    loop=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['wall_seconds'])" "$dir/guarantee.json")
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$ranks" "$rep" "$(python3 -c "import sys; print(float(sys.argv[2]) - float(sys.argv[1]))" "$t0" "$t1")" \
      "${block:-}" "${wait:-}" "${gather:-}" "${bytes:-}" "$members" "$loop" >> "$log"
    echo "mpi_scaling.sh: rep $rep, $ranks ranks: $(tail -1 "$log" | cut -f3) s"
  done
done
# Tuning: the default search (each CMA-ES generation split over the ranks; a single point of
# its minimax stage has one scenario, which cannot be split) and robust tuning of the envelope
# problem (rounds of tune and stress; each evaluation runs the problem's scenarios and 4
# members', split over the ranks), wall time from outside; TUNE_PROBLEM, ROBUST_PROBLEM and
# ROBUST_BUDGET override them.
tune_problem=${TUNE_PROBLEM:-problems/quad_450.yaml}
robust_problem=${ROBUST_PROBLEM:-problems/quad_450_envelope.yaml}
robust_budget=${ROBUST_BUDGET:-60}
printf 'what\tranks\trep\twall_s\tevaluations\texit\n' > "$out/tune.tsv"
for rep in $(seq 1 "$reps"); do
  for what in default robust; do
    for ranks in plain 1 2 4; do
      dir="$out/tune_${what}_$ranks"
      if [ "$ranks" = plain ]; then cmd=("$bin"); else
        cmd=("$mpirun" --allow-run-as-root --oversubscribe -np "$ranks" "$bin"); fi
      if [ "$what" = default ]; then args=(tune "$tune_problem" --budget 200); else
        args=(tune "$robust_problem" --budget "$robust_budget"); fi
      t0=$(date +%s.%N)
      "${cmd[@]}" "${args[@]}" --threads 1 --quiet --no-report --force --out "$dir" > /dev/null 2>&1 && rc=0 || rc=$?
      t1=$(date +%s.%N)
      ev=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['evaluations'])" "$dir/tune.json")
      printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$what" "$ranks" "$rep" \
        "$(python3 -c "import sys; print(float(sys.argv[2]) - float(sys.argv[1]))" "$t0" "$t1")" "$ev" "$rc" >> "$out/tune.tsv"
    done
  done
done

# verify (Theorem 1, set-sampled evidence): the refutation runs, samples and local
# maximisations split over the ranks; VERIFY_PROBLEM overrides the problem.
verify_problem=${VERIFY_PROBLEM:-problems/hover_450_practical.yaml}
printf 'ranks\trep\twall_s\texit\n' > "$out/verify.tsv"
for rep in $(seq 1 "$reps"); do
  for ranks in plain 1 2 4; do
    dir="$out/verify_$ranks"
    if [ "$ranks" = plain ]; then cmd=("$bin"); else
      cmd=("$mpirun" --allow-run-as-root --oversubscribe -np "$ranks" "$bin"); fi
    t0=$(date +%s.%N)
    "${cmd[@]}" verify "$verify_problem" --evidence set-sampled --threads 1 --no-report --force --out "$dir" > /dev/null 2>&1 && rc=0 || rc=$?
    t1=$(date +%s.%N)
    printf '%s\t%s\t%s\t%s\n' "$ranks" "$rep" "$(python3 -c "import sys; print(float(sys.argv[2]) - float(sys.argv[1]))" "$t0" "$t1")" "$rc" >> "$out/verify.tsv"
  done
done
for ranks in 2 4; do
  cmp -s "$out/verify_plain/certificate.json" "$out/verify_$ranks/certificate.json" \
    && echo "mpi_scaling.sh: verify at $ranks ranks gave the plain run's certificate.json" \
    || { echo "mpi_scaling.sh: verify at $ranks ranks and the plain run differ" >&2; exit 1; }
done

# mpirun's own cost: launching a job of trivial processes, and its teardown when a process
# exits non-zero (the guarantee's "not established" is exit 1, and mpirun then aborts the job).
printf 'ranks\trep\ttrue_s\tfalse_s\n' > "$out/mpirun.tsv"
for rep in $(seq 1 "$reps"); do
  for ranks in 1 2 4; do
    row="$ranks\t$rep"
    for prog in /bin/true /bin/false; do
      t0=$(date +%s.%N)
      "$mpirun" --allow-run-as-root --oversubscribe -np "$ranks" "$prog" > /dev/null 2>&1 || true
      t1=$(date +%s.%N)
      row="$row\t$(python3 -c "import sys; print(float(sys.argv[2]) - float(sys.argv[1]))" "$t0" "$t1")"
    done
    printf "$row\n" >> "$out/mpirun.tsv"
  done
done
cmp -s <(python3 -c "import json,sys; j=json.load(open(sys.argv[1])); [j.pop(k) for k in ('wall_seconds','threads')]; print(json.dumps(j, sort_keys=True))" "$out/run_plain/guarantee.json") \
       <(python3 -c "import json,sys; j=json.load(open(sys.argv[1])); [j.pop(k) for k in ('wall_seconds','threads')]; print(json.dumps(j, sort_keys=True))" "$out/run_4/guarantee.json") \
  && echo "mpi_scaling.sh: 4 ranks gave the plain run's guarantee.json (timings aside)" \
  || { echo "mpi_scaling.sh: 4 ranks and the plain run differ" >&2; exit 1; }
untimed() { python3 -c "import json,sys; j=json.load(open(sys.argv[1])); [j.pop(k, None) for k in ('wall_seconds','threads','cpu_seconds')]; print(json.dumps(j, sort_keys=True))" "$1"; }
for what in default robust; do
  for ranks in 2 4; do
    cmp -s <(untimed "$out/tune_${what}_plain/tune.json") <(untimed "$out/tune_${what}_$ranks/tune.json") \
      && echo "mpi_scaling.sh: $what tuning at $ranks ranks gave the plain run's tune.json (timings aside)" \
      || { echo "mpi_scaling.sh: $what tuning at $ranks ranks and the plain run differ" >&2; exit 1; }
  done
done
# What one run of each of the robust problem's scenarios costs (right-hand-side evaluations,
# deterministic): the split is by count, so unequal costs bound the speed-up.
"$bin" simulate "$robust_problem" --no-report --force --out "$out/simulate_robust" > /dev/null 2>&1 || true
nproc > "$out/cores.txt"
