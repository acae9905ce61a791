#!/usr/bin/env bash
# The layering of src/, checked (ctest: layering.includes). Modules in dependency order: a file
# of a module may include only its own module and modules before it in this list. Third-party
# headers stay where the README "Layout" puts them: yaml-cpp in problem/, NLopt, Ceres and
# OpenMP in the .cc files of tune/ and certify/, MPI in cluster/ only, nlohmann/json in .cc
# files (and the internal app/json_util.h, certify/json_support.h and report/ internals) only,
# never in a public header of another module.
# One awk pass over every file (a shell loop per include line took 14 s; this takes well under
# one), with the messages the self-test (check_layers_selftest.sh) expects.
set -euo pipefail
root="${1:-$(dirname "${BASH_SOURCE[0]}")/..}"
cd "$root/src"
order="common cluster model scenario control sim cost certify tune assure problem report app cli"
mapfile -t files < <(find . \( -name '*.h' -o -name '*.cc' \) | sort)
out=$(awk -v order="$order" '
BEGIN { n = split(order, o, " "); for (i = 1; i <= n; i++) rank[o[i]] = i }
FNR == 1 {
  split(FILENAME, parts, "/"); module = parts[2]; file = substr(FILENAME, 3)
  header = FILENAME ~ /\.h$/
  if (!(module in rank)) print FILENAME ": module '\''" module "'\'' is not in the layer list"
}
/^#include "/ {
  inc = $0; sub(/^#include "/, "", inc); sub(/".*/, "", inc)
  if (index(inc, "/") == 0) next
  dep = substr(inc, 1, index(inc, "/") - 1)
  if ((dep in rank) && (module in rank) && rank[dep] > rank[module])
    print "src/" file ":" FNR ": " module "/ includes " inc ", a layer above it (order: " order ")"
}
/^#include <yaml-cpp\// { if (module != "problem") print "src/" file ": yaml-cpp outside problem/" }
/^#include <mpi\.h>/ { if (module != "cluster") print "src/" file ": mpi.h outside cluster/" }
/^#include <(nlopt|ceres\/|omp\.h)/ {
  if (module != "tune" && module != "certify") print "src/" file ": NLopt, Ceres or OpenMP outside tune/ and certify/"
  if (header) print "src/" file ": NLopt, Ceres or OpenMP in a header"
}
/^#include <nlohmann\// {
  if (header && file != "app/json_util.h" && file != "report/run_data.h" && file != "certify/json_support.h")
    print "src/" file ": nlohmann/json in a header (allowed: app/json_util.h, report/run_data.h, certify/json_support.h)"
}
' "${files[@]}")
if [[ -n "$out" ]]; then echo "$out"; echo "layering: FAILED"; exit 1; fi
echo "layering: every include goes down the layers ($order)"
