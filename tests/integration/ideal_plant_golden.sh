#!/usr/bin/env bash
# The paper's plant is locked: `actuation: ideal` (the default) must give the same metrics.json
# , problem.yaml and trace bytes as when the golden files of tests/data/golden/ideal/ were written (before the
# rotor chain existed). Usage: ideal_plant_golden.sh QUADTUNE SOURCE_DIR [--write]
# --write regenerates the golden files (only for a deliberate change of the ideal plant).
set -euo pipefail
bin=$1
src=$2
write=${3:-}
golden=$src/tests/data/golden/ideal
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failed=0
while read -r name problem gains; do
  [[ -z "$name" || "$name" == \#* ]] && continue
  args=("$src/$problem" --out "$work/$name" --no-report)
  [[ "$gains" != "-" ]] && args+=(--gains "$src/$gains")
  if ! "$bin" simulate "${args[@]}" > "$work/$name.log" 2>&1; then
    echo "FAIL $name: quadtune simulate failed:"; cat "$work/$name.log"; failed=1; continue
  fi
  grep -v '^  "version": ' "$work/$name/metrics.json" > "$work/$name.metrics.json"
  (cd "$work/$name" && sha256sum problem.yaml trace*.csv) > "$work/$name.traces.sha256"
  if [[ "$write" == "--write" ]]; then
    cp "$work/$name.metrics.json" "$work/$name.traces.sha256" "$golden/"
    continue
  fi
  for f in metrics.json traces.sha256; do
    if ! cmp -s "$work/$name.$f" "$golden/$name.$f"; then
      echo "FAIL $name: $f differs from $golden/$name.$f:"
      diff "$golden/$name.$f" "$work/$name.$f" | head -20 || true
      failed=1
    fi
  done
done < "$golden/cases.txt"
[[ $failed == 0 ]] && echo "ideal plant: every golden run is byte-identical"
exit $failed
