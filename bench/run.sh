#!/usr/bin/env bash
# Every performance target of the project measured beside the tool it is compared with, in one
# run: installs vips, nginx, wrk, hyperfine and libnoise (scripts/install-deps.sh --bench), builds
# the Release tree, and prints each figure with its ratio. The machine is shared and noisy: every
# figure is a median of several runs.
#   bench/run.sh
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/bench/bench_lib.sh"
bench_ready
export BLENDTILE_BENCH_READY=1
echo "blendtile benchmarks on $(nproc) cores, $(date -u +%Y-%m-%d)"
"$root/bench/map_vs_vips.sh" 10
"$root/bench/stochastic_vs_vips.sh" 10
"$root/bench/serve_vs_nginx.sh" 5 5 | tail -6
"$root/bench/proxy_vs_static.sh" 5 5 | tail -2
"$root/bench/core_ratios.sh" 5
"$root/bench/tile_vs_convsep.sh" 10
"$root/bench/shade_ratios.sh" 5
"$root/bench/large_upload_vs_vips.sh" 3
