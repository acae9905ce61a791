#!/usr/bin/env bash
# check_layers.sh must fail on a planted upward include and a planted third-party header.
set -uo pipefail
root="${1:-$(dirname "${BASH_SOURCE[0]}")/..}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
status=0
plant() {  # plant FILE LINE: copy src/, put LINE first in FILE, expect a failure naming FILE
  rm -rf "$tmp/src" && cp -r "$root/src" "$tmp/src"
  sed -i "1i $2" "$tmp/src/$1"
  if out=$(bash "$root/cmake/check_layers.sh" "$tmp" 2>&1); then
    echo "not detected: '$2' in src/$1"; status=1
  elif ! grep -q "src/$1" <<<"$out"; then
    echo "detected, but the message does not name src/$1: $out"; status=1
  fi
}
plant tune/tuner.cc '#include "app/stress.h"'
plant model/airframe.h '#include "cost/metrics.h"'
plant cost/metrics.cc '#include <yaml-cpp/yaml.h>'
plant sim/simulate.cc '#include <omp.h>'
plant certify/verify.h '#include <nlohmann/json.hpp>'
plant app/guarantee.cc '#include <mpi.h>'
plant common/errors.h '#include "cluster/cluster.h"'
# And the tree as it is passes.
bash "$root/cmake/check_layers.sh" "$root" > /dev/null || { echo "the clean tree fails"; status=1; }
(( status == 0 )) && echo "check_layers.sh detects every planted fault"
exit $status
