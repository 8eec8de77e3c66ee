#!/usr/bin/env bash
# Issue 13's speed targets: a 4096² 8-bit stochastic map of a 128² gravel tile at zlib level 1,
# whole process, against `vips replicate` of the same tile to 4096² (PNG, compression 1) in the
# same hyperfine run (medians; target <= 1.5x vips' time: vips only copies, the map computes and
# compresses pixels that never repeat); and the stochastic kernel alone on one thread (Google
# Benchmark, medians; target >= 100 Mpix/s).
#   bench/stochastic_vs_vips.sh [RUNS]        default 10 timed runs
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/bench/bench_lib.sh"
bench_ready
runs=${1:-10}
bin=${CLI_BIN:-$root/build/cli/blendtile}
bench_bin=${BENCH_BIN:-$root/build/bench/blendtile_bench}
testdata=${BLENDTILE_TESTDATA:-$root/build/testdata}
[[ -f $testdata/gravel.png ]] || "$root/scripts/fetch-test-images.sh" "$testdata" >/dev/null
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
# The tile vips replicates is the one the map is made of: the same recipe.
"$bin" tile --texture "$testdata/gravel.png" --size 128 -o T.png

map="$bin map --texture $testdata/gravel.png --size 128 --width 4096 --height 4096"
map+=" --arrangement stochastic --compression 1 -o out.png"
hyperfine --style basic --warmup 2 --runs "$runs" --export-json times.json \
  -n blendtile "$map" \
  -n vips "vips replicate T.png 'vips.png[compression=1]' 32 32" >/dev/null
for f in out.png vips.png; do
  [[ $(vipsheader -f width "$f")x$(vipsheader -f height "$f") == 4096x4096 ]] ||
    { echo "stochastic_vs_vips: $f is not 4096x4096"; exit 1; }
done

"$bench_bin" --benchmark_filter='BM_StochasticRows' --benchmark_repetitions=5 \
  --benchmark_report_aggregates_only=true --benchmark_format=json >kernel.json 2>/dev/null

python3 - "$(stat -c %s out.png)" "$(stat -c %s vips.png)" "$map" <<'PY'
import json, sys
r = {x["command"]: x for x in json.load(open("times.json"))["results"]}
b, v = r["blendtile"]["median"], r["vips"]["median"]
print(f"1. stochastic map 4096x4096 of a 128x128 gravel tile, zlib 1, whole process (medians): "
      f"blendtile {b*1000:.1f} ms, vips replicate {v*1000:.1f} ms")
print(f"   ratio blendtile/vips = {b/v:.2f}   (target <= 1.5); "
      f"files {int(sys.argv[1])} and {int(sys.argv[2])} bytes")
print(f"   command: {sys.argv[3]}")
print("2. stochastic kernel, one thread (median of 5, CPU time; target >= 100 Mpix/s):")
for x in json.load(open("kernel.json"))["benchmarks"]:
    if x.get("aggregate_name") != "median":
        continue
    name = x["run_name"].removeprefix("BM_")
    tile, size = name.split("/")[1:3]
    out = "8-bit" if name.startswith("StochasticRows8") else "float"
    print(f"   {size}x{size} map of a {tile}x{tile} tile, {out} output: "
          f"{x['items_per_second']/1e6:.0f} Mpix/s")
PY
