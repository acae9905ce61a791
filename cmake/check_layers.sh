#!/usr/bin/env bash
# The layering of src/, checked (ctest: layering.includes). Modules in dependency order: a file
# of a module may include only its own module and modules before it in this list. Third-party
# headers stay where the README "Layout" puts them: yaml-cpp in problem/, NLopt, Ceres and
# OpenMP in the .cc files of tune/ and certify/, nlohmann/json in .cc files (and the internal
# app/json_util.h, certify/json_support.h and report/ internals) only, never in a public header
# of another module.
set -euo pipefail
root="${1:-$(dirname "${BASH_SOURCE[0]}")/..}"
cd "$root/src"
order=(common cluster model scenario control sim cost certify tune assure problem report app cli)
declare -A rank
for i in "${!order[@]}"; do rank[${order[$i]}]=$i; done
fail=0
for file in $(find . -name '*.h' -o -name '*.cc' | sort); do
  module=$(echo "$file" | cut -d/ -f2)
  [[ -n "${rank[$module]:-}" ]] || { echo "$file: module '$module' is not in the layer list"; fail=1; continue; }
  while IFS= read -r line; do
    inc=$(echo "$line" | sed -E 's/^[0-9]+:#include "([^"]+)".*/\1/')
    num=${line%%:*}
    dep=${inc%%/*}
    [[ "$inc" == */* ]] || continue
    if [[ -z "${rank[$dep]:-}" ]]; then continue; fi
    if (( ${rank[$dep]} > ${rank[$module]} )); then
      echo "src/${file#./}:$num: $module/ includes $inc, a layer above it (order: ${order[*]})"
      fail=1
    fi
  done < <(grep -n '^#include "' "$file" || true)
  third() { grep -n -E "$1" "$file" || true; }
  if [[ "$module" != problem ]] && [[ -n "$(third '^#include <yaml-cpp/')" ]]; then
    echo "src/${file#./}: yaml-cpp outside problem/"; fail=1
  fi
  if [[ "$module" != cluster ]] && [[ -n "$(third '^#include <mpi\.h>')" ]]; then
    echo "src/${file#./}: mpi.h outside cluster/"; fail=1
  fi
  if [[ "$module" != tune && "$module" != certify ]] && [[ -n "$(third '^#include <(nlopt|ceres/|omp\.h)')" ]]; then
    echo "src/${file#./}: NLopt, Ceres or OpenMP outside tune/ and certify/"; fail=1
  fi
  if [[ "$file" == *.h ]] && [[ -n "$(third '^#include <(nlopt|ceres/|omp\.h)')" ]]; then
    echo "src/${file#./}: NLopt, Ceres or OpenMP in a header"; fail=1
  fi
  # nlohmann/json: .cc files, and only these headers (internal to their module).
  if [[ "$file" == *.h && "$file" != ./app/json_util.h && "$file" != ./report/run_data.h &&
        "$file" != ./certify/json_support.h ]] &&
     [[ -n "$(third '^#include <nlohmann/')" ]]; then
    echo "src/${file#./}: nlohmann/json in a header (allowed: app/json_util.h, report/run_data.h, certify/json_support.h)"; fail=1
  fi
done
if (( fail )); then echo "layering: FAILED"; exit 1; fi
echo "layering: every include goes down the layers (${order[*]})"
