#!/usr/bin/env bash
# Configures and builds one tree, installing first what its configuration needs (only when it
# configures: a tree built before starts building at once). scripts/build.sh [DIR] [cmake args…]
#   DIR defaults to build (Release, with tests and benchmarks). Used by run.sh, test.sh, fuzz.sh
#   and the benchmarks.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build}
shift || true
if [[ ! -f "$dir/build.ninja" ]]; then
  # The packages follow the options: tests or benchmarks need the test tools, fuzzers clang.
  tests=ON bench=ON fuzz=OFF
  for arg in "$@"; do
    case "$arg" in
      -DBLENDTILE_BUILD_TESTS=*) tests=${arg#*=} ;;
      -DBLENDTILE_BUILD_BENCH=*) bench=${arg#*=} ;;
      -DBLENDTILE_BUILD_FUZZ=*) fuzz=${arg#*=} ;;
    esac
  done
  if [[ $tests != OFF || $bench != OFF ]]; then mode=""
  elif [[ $fuzz != OFF ]]; then mode=--fuzz
  else mode=--build
  fi
  scripts/install-deps.sh ${mode:+"$mode"} >&2
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
fi
cmake --build "$dir" --parallel "$(nproc)"
