#!/usr/bin/env bash
# quadtune set-up: installs the Debian 12 packages that are missing, builds, and runs a job.
#
#   bash setup.sh demo    set up, then simulate the paper problem (problems/ha_park_2022.yaml)
#   bash setup.sh test    set up, then build with the ci preset and run the whole test suite;
#                         then the same suite under ASan + UBSan (asan preset), then the
#                         libFuzzer targets (fuzz preset, clang): short fuzz runs + regressions
#   bash setup.sh bench   set up (plus python3-numpy, python3-scipy), build in Release, run the
#                         benchmark suite and the NumPy/SciPy reference; JSON, table and
#                         scaling figure in out/bench/ (README "Speed")
#   bash setup.sh deps    print the Debian packages quadtune needs
#
# Installing needs root (or sudo). Without either, install the packages that `deps` prints by
# other means and set QUADTUNE_NO_INSTALL=1.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"

PACKAGES=(cmake g++ make pkg-config libeigen3-dev libnlopt-cxx-dev libceres-dev libyaml-cpp-dev
          libcli11-dev nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev gnuplot-nox
          chromium clang libclang-rt-14-dev libomp-dev llvm-14 libmpfr-dev)
# libmpfr-dev: correctly rounded sin, cos, atan for interval evidence (src/certify/interval.cc).
# clang, libclang-rt-14-dev (libFuzzer and the clang sanitizer runtimes), libomp-dev (clang's
# OpenMP) and llvm-14 (llvm-symbolizer, for symbolised fuzzer reports): the fuzz preset only.

# Open MPI, for the MPI build (CMake QUADTUNE_MPI, presets mpi and ci; docs/cluster.md): the
# test job and cluster users only. The default build (demo, release) has no MPI.
MPI_PACKAGES=(libopenmpi-dev openmpi-bin)

# The benchmark's plain reference point (tests/bench/numpy_paper.py) and the tuner's peers
# (tests/bench/peer_bench.py: CMA-ES and Optuna TPE, run against quadtune, never by it) only.
BENCH_PACKAGES=(python3 python3-numpy python3-scipy python3-cmaes python3-optuna)

install_missing() {  # $@ = extra packages
  local missing=()
  for p in "${PACKAGES[@]}" "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  if [ "${QUADTUNE_NO_INSTALL:-0}" = 1 ]; then
    echo "setup.sh: missing packages: ${missing[*]} (QUADTUNE_NO_INSTALL=1, not installing)" >&2
    exit 2
  fi
  local sudo=()
  if [ "$(id -u)" != 0 ]; then
    if command -v sudo >/dev/null 2>&1; then sudo=(sudo); else
      echo "setup.sh: need root to install: ${missing[*]}" >&2
      echo "  run as root, or install them yourself and set QUADTUNE_NO_INSTALL=1" >&2
      exit 2
    fi
  fi
  echo "setup.sh: installing ${missing[*]}"
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

build() {  # $1 = preset
  cmake --preset "$1" >/dev/null
  cmake --build --preset "$1"
}

stage() {  # $1 = what; prints a timestamped line, so CI logs show how long each part takes
  echo "setup.sh: [$(date -u +%H:%M:%S)] $1"
}

case "${1:-}" in
  deps) printf '%s\n' "${PACKAGES[@]}" "${MPI_PACKAGES[@]}" ;;
  demo)
    install_missing
    build release
    ./build/release/src/cli/quadtune simulate problems/ha_park_2022.yaml --out out/ha_park_2022 --force
    ;;
  bench)
    install_missing "${BENCH_PACKAGES[@]}"
    build release
    mkdir -p out/bench
    stage "bench: closed loop (tests/bench/simulation_bench.cc)"
    ./build/release/tests/bench/quadtune_bench --benchmark_min_time=1 \
        --benchmark_out=out/bench/simulation.json --benchmark_out_format=json
    stage "bench: tuning, certificate, scaling (tests/bench/tune_bench.cc)"
    QUADTUNE_SOURCE_DIR="$PWD" ./build/release/tests/bench/quadtune_tune_bench \
        --benchmark_out=out/bench/tune.json --benchmark_out_format=json
    stage "bench: stress and class guarantee (tests/bench/assurance_bench.cc)"
    QUADTUNE_SOURCE_DIR="$PWD" ./build/release/tests/bench/quadtune_assurance_bench \
        --benchmark_out=out/bench/assurance.json --benchmark_out_format=json
    stage "bench: NumPy/SciPy reference (tests/bench/numpy_paper.py)"
    /usr/bin/python3 tests/bench/numpy_paper.py --repetitions 2 > out/bench/numpy.json.tmp
    mv out/bench/numpy.json.tmp out/bench/numpy.json
    stage "bench: table and scaling figure"
    /usr/bin/python3 tests/bench/bench_table.py out/bench
    gnuplot -e "dir='out/bench'" tests/bench/scaling.gp
    echo "setup.sh: wrote out/bench/{simulation,tune,assurance,numpy}.json, table.md, scaling.svg"
    ;;
  test)
    # README "Reliability": each stage fails the run on its own; all three always run in CI.
    install_missing "${MPI_PACKAGES[@]}"
    stage "ci: build"
    build ci
    stage "ci: tests"
    ctest --preset ci
    stage "asan: build (gcc, ASan + UBSan, halting at the first report)"
    build asan
    stage "asan: tests"
    ctest --preset asan
    stage "fuzz: build (clang, libFuzzer + ASan + UBSan)"
    build fuzz
    stage "fuzz: fuzz runs and regressions"
    ctest --preset fuzz
    stage "done"
    ;;
  *)
    sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'
    exit 2
    ;;
esac
