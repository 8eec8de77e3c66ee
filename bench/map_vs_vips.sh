#!/usr/bin/env bash
# Issue targets 1 and 2: `blendtile map` against `vips replicate` for the same map of a 128² tile
# at zlib level 1, whole process against whole process. Times the 4096² map in one hyperfine run
# (medians), and measures the peak resident memory of the 8192² map (GNU time, median of RUNS).
#   bench/map_vs_vips.sh [RUNS]        default 10 timed runs, 3 memory runs
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/bench/bench_lib.sh"
bench_ready
runs=${1:-10}
bin=${CLI_BIN:-$root/build/cli/blendtile}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
"$bin" tile --perlin --size 128 -o T.png

hyperfine --style basic --warmup 2 --runs "$runs" --export-json times.json \
  -n blendtile "$bin map --texture T.png --width 4096 --height 4096 --compression 1 -o out.png" \
  -n vips "vips replicate T.png 'vips.png[compression=1]' 32 32" >/dev/null
# blendtile does more than vips here: it makes the tile from T.png (periodic component, one
# B-spline level) before tiling it. Both outputs must at least be 4096² PNGs.
for f in out.png vips.png; do
  [[ $(vipsheader -f width "$f")x$(vipsheader -f height "$f") == 4096x4096 ]] ||
    { echo "map_vs_vips: $f is not 4096x4096"; exit 1; }
done

peak_kib() { /usr/bin/time -f %M "$@" 2>&1 >/dev/null | tail -1; }
: >memory.txt
for _ in 1 2 3; do
  echo "$(peak_kib "$bin" map --texture T.png --width 8192 --height 8192 --compression 1 -o big.png) \
$(peak_kib vips replicate T.png 'vips-big.png[compression=1]' 64 64)" >>memory.txt
done

python3 - "$(stat -c %s out.png)" "$(stat -c %s vips.png)" <<'PY'
import json, statistics, sys
r = {x["command"]: x for x in json.load(open("times.json"))["results"]}
b, v = r["blendtile"]["median"], r["vips"]["median"]
print(f"1. map 4096x4096 of a 128x128 tile, zlib 1, whole process (medians): "
      f"blendtile {b*1000:.1f} ms, vips replicate {v*1000:.1f} ms")
print(f"   ratio blendtile/vips = {b/v:.2f}   (target <= 0.5); "
      f"files {int(sys.argv[1])} and {int(sys.argv[2])} bytes")
rows = [list(map(int, l.split())) for l in open("memory.txt")]
bm, vm = statistics.median(x[0] for x in rows), statistics.median(x[1] for x in rows)
print(f"2. map 8192x8192 peak resident memory (median of {len(rows)}): "
      f"blendtile {bm/1024:.1f} MiB, vips {vm/1024:.1f} MiB")
print(f"   ratio blendtile/vips = {bm/vm:.2f}   (target <= 1.0)")
PY
