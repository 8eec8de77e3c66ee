#!/usr/bin/env bash
# Issue target 5: the tile pipeline (defaults: periodic component, one B-spline level) on a 1024²
# photograph against `vips convsep` with a 32-tap separable mask on the same image, both reading
# and writing PNG at zlib level 6, whole process against whole process (hyperfine medians).
#   bench/tile_vs_convsep.sh [RUNS] [TESTDATA_DIR]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/bench/bench_lib.sh"
bench_ready
runs=${1:-10}
testdata=${2:-$root/build/testdata}
bin=${CLI_BIN:-$root/build/cli/blendtile}
"$root/scripts/fetch-test-images.sh" "$testdata" >/dev/null
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
# astronaut.png (512², RGB) doubled and made gray: a 1024² photograph.
vips resize "$testdata/astronaut.png" big.png 2
vips colourspace big.png gray.png b-w
python3 -c "
import math
taps = [round(1000 * math.exp(-((i - 15.5) / 6) ** 2)) for i in range(32)]
print(32, 1, sum(taps), 0)
print(' '.join(map(str, taps)))" >mask.mat

hyperfine --style basic --warmup 2 --runs "$runs" --export-json times.json \
  -n blendtile "$bin tile --texture gray.png --size 1024 --compression 6 -o tile.png" \
  -n vips "vips convsep gray.png 'conv.png[compression=6]' mask.mat" >/dev/null
python3 - <<'PY'
import json
r = {x["command"]: x for x in json.load(open("times.json"))["results"]}
b, v = r["blendtile"]["median"], r["vips"]["median"]
print(f"5. tile pipeline 1024x1024 from a PNG photograph, to PNG, whole process (medians): "
      f"blendtile {b*1000:.1f} ms, vips convsep 32 taps {v*1000:.1f} ms")
print(f"   ratio blendtile/vips = {b/v:.2f}   (target < 1)")
PY
