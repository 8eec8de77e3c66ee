#!/usr/bin/env bash
# Issue 15's figure: a 4096² shade of a 256² tile (4 variants) against the same map alone, per
# function and arrangement (medians of REPS repetitions of bench/shade_bench.cc, all in one run):
# the rows an encoder takes, and the 8-bit PNG at zlib level 6 the server makes by default. The
# repetitions of all of them run in a random order, so that a shared machine's load falls on
# the map and the shades alike.
#   bench/shade_ratios.sh [REPS]
# glibc's allocator is fixed for the run: its mmap threshold otherwise rises with the largest
# block freed, so whether a shade's buffers were reused heap or fresh pages (some 8 us a page on
# a virtual machine) depended on which benchmark ran before it (a stochastic normal map: 86 or
# 155 ms). Here memory is reused, so the ratios are the computation's; the server's own settings
# (server.cc: a 256 KiB threshold, fresh pages for large buffers) are another run:
#   GLIBC_TUNABLES=glibc.malloc.mmap_threshold=262144:glibc.malloc.arena_max=4 bench/shade_ratios.sh
set -euo pipefail
export GLIBC_TUNABLES=${GLIBC_TUNABLES-glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=1073741824}
root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/bench/bench_lib.sh"
bench_ready
reps=${1:-5}
build=${BUILD_DIR:-$root/build}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$build/bench/blendtile_bench" --benchmark_filter='BM_MapRows|BM_ShadeRows|BM_MapEncodePng|BM_ShadeEncodePng' \
  --benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true \
  --benchmark_enable_random_interleaving=true \
  --benchmark_format=json >"$work/shade.json"
python3 - "$work/shade.json" <<'PY'
import json, sys
med = {b["run_name"]: b for b in json.load(open(sys.argv[1]))["benchmarks"]
       if b.get("aggregate_name") == "median"}
def ms(name): return med[name]["real_time"] * {"ms": 1, "us": 1e-3, "ns": 1e-6}[med[name]["time_unit"]]
fns = ["ramp", "marble", "wood", "clouds", "normal"]
for a, arrangement in enumerate(["cells", "stochastic"]):
    render, encode = ms(f"BM_MapRows/{a}/real_time"), ms(f"BM_MapEncodePng/{a}/real_time")
    print(f"4096² {arrangement} map alone: rows {render:.1f} ms, PNG {encode:.1f} ms")
    for i, fn in enumerate(fns):
        r = ms(f"BM_ShadeRows/{i}/{a}/real_time")
        e = ms(f"BM_ShadeEncodePng/{i}/{a}/real_time")
        print(f"{fn:>7}: rows {r:7.1f} ms ({r / render:5.2f}x the map's); "
              f"PNG {e:7.1f} ms ({e / encode:5.2f}x the map's)")
PY
