#!/usr/bin/env bash
# Times `blendtile map` against `vips replicate` for the same 4096² map of a 128² tile, whole
# process against whole process, in one hyperfine run, and prints the ratio of the medians.
#   bench/map_vs_vips.sh [RUNS]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
runs=${1:-10}
"$root/scripts/install-deps.sh" --bench >/dev/null
"$root/scripts/build.sh" "$root/build" >/dev/null
bin="$root/build/cli/blendtile"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
"$bin" tile --perlin --size 128 -o T.png

hyperfine --style basic --warmup 2 --runs "$runs" --export-json times.json \
  -n blendtile "$bin map --texture T.png --width 4096 --height 4096 --compression 1 -o out.png" \
  -n vips "vips replicate T.png 'vips.png[compression=1]' 32 32"

python3 - <<'PY'
import json
r = {x["command"]: x for x in json.load(open("times.json"))["results"]}
b, v = r["blendtile"]["median"], r["vips"]["median"]
print(f"map 4096x4096 from a 128x128 tile, zlib 1: blendtile {b*1000:.0f} ms, vips {v*1000:.0f} ms (medians)")
print(f"ratio blendtile/vips = {b/v:.2f}")
PY
ls -l out.png vips.png | awk '{print "  " $5 " bytes  " $9}'
