#!/usr/bin/env bash
# Configures and builds one tree. scripts/build.sh [DIR] [extra cmake args…]
#   DIR defaults to build (Release). Used by run.sh, test.sh and the benchmarks.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build}
shift || true
if [[ ! -f "$dir/build.ninja" ]]; then
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
fi
cmake --build "$dir" --parallel "$(nproc)"
