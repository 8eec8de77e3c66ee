#!/usr/bin/env bash
# Benchmark 11: a 16-megapixel photograph, 4096² RGB (made here from coffee.png, as a PNG at zlib
# level 6 with every filter, about 9.7 MB, and a JPEG at quality 90), against vips on the same
# files: decoding alone (`blendtile score` beside `vips colourspace … b-w`), the whole 4096² tile
# beside vips' grey + cast to float + 32-tap `convsep` + PNG, and a 1024² crop of it. Whole
# processes, hyperfine medians; peak RSS from /usr/bin/time, also per source pixel. And the
# server: the multipart upload of each file (`curl -F image=@…` to /v1/tiles, its 4096² tile)
# and the request of that tile's image, end to end, each run on a fresh server with
# `--cache-mb 256`, so that its VmHWM is that upload's; medians of the time and of VmHWM over the
# idle server's VmRSS.
#   bench/large_upload_vs_vips.sh [RUNS] [TESTDATA_DIR]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/bench/bench_lib.sh"
bench_ready
runs=${1:-5}
testdata=${2:-$root/build/testdata}
bin=${CLI_BIN:-$root/build/cli/blendtile}
server_bin=${SERVER_BIN:-$root/build/server/blendtile-server}
source "$root/tests/server_lib.sh"
"$root/scripts/fetch-test-images.sh" "$testdata" >/dev/null
work=$(mktemp -d)
server_pid=""
trap 'stop_pids ${server_pid:+"$server_pid"}; rm -rf "$work"' EXIT
cd "$work"
vips thumbnail "$testdata/coffee.png" big.v 4096 --height 4096 --size force
vips copy big.v "big.png[compression=6,filter=all]"
vips copy big.v "big.jpg[Q=90]"
rm big.v
python3 -c "
import math
taps = [round(1000 * math.exp(-((i - 15.5) / 6) ** 2)) for i in range(32)]
print(32, 1, sum(taps), 0)
print(' '.join(map(str, taps)))" >mask.mat

# vips' pipeline, one command per step through its own .v files, as a user would chain them.
vips_tile() {
  echo "vips colourspace $1 grey.v b-w && vips cast grey.v float.v float &&" \
    "vips convsep float.v 'conv.png[compression=6]' mask.mat"
}
names=(score vips_grey tile_png vips_tile_png tile_jpg vips_tile_jpg crop_1024)
commands=(
  "$bin score big.png"
  "vips colourspace big.png grey.png b-w"
  "$bin tile --texture big.png --compression 6 -o tile.png"
  "$(vips_tile big.png)"
  "$bin tile --texture big.jpg --compression 6 -o tile.png"
  "$(vips_tile big.jpg)"
  "$bin tile --texture big.png --size 1024 --compression 6 -o crop.png"
)
args=()
for i in "${!names[@]}"; do args+=(-n "${names[$i]}" "${commands[$i]}"); done
hyperfine --style basic --warmup 1 --runs "$runs" --export-json times.json "${args[@]}" >/dev/null

# Peak resident memory of one run of each (kB, as GNU time prints it).
: >peaks.txt
for i in "${!names[@]}"; do
  /usr/bin/time -f "${names[$i]} %M" -a -o peaks.txt sh -c "${commands[$i]}" >/dev/null
done

# kB of a /proc/PID/status field.
status_kib() { awk -v f="$1:" '$1 == f { print $2 }' "/proc/$server_pid/status"; }
# One run: a fresh server, its idle VmRSS, the upload of FILE → tile → its image, VmHWM after.
# Appends "NAME seconds idle_kib hwm_kib" to server.txt.
upload_to_tile() {
  rm -rf data
  start_server server.log "$server_bin" --data-dir "$work/data" --cache-mb 256
  sleep 0.5  # settled: the idle figure is the server's own, not its start-up's
  local idle start id end hwm
  idle=$(status_kib VmRSS)
  start=$(date +%s.%N)
  id=$(curl -sSf -F "image=@$2" "$server_url/v1/tiles" | jq -r .id)
  curl -sSf -o server_tile.png "$server_url/v1/tiles/$id/image"
  end=$(date +%s.%N)
  hwm=$(status_kib VmHWM)
  stop_pids "$server_pid"
  server_pid=""
  echo "$1 $(awk -v s="$start" -v e="$end" 'BEGIN { print e - s }') $idle $hwm" >>server.txt
}
: >server.txt
for _ in $(seq "$runs"); do
  upload_to_tile server_jpg big.jpg
  upload_to_tile server_png big.png
done

python3 - "$(stat -c %s big.png)" "$(stat -c %s big.jpg)" <<'PY'
import json, sys
png_bytes, jpg_bytes = int(sys.argv[1]), int(sys.argv[2])
t = {x["command"]: x["median"] for x in json.load(open("times.json"))["results"]}
peak = {}
for line in open("peaks.txt"):
    name, kb = line.split()
    peak[name] = int(kb) * 1024
pixels = 4096 * 4096
mb = lambda b: f"{b / 1e6:.0f} MB"
def row(label, ours, theirs, target):
    print(f"   {label}: blendtile {t[ours]:.2f} s, {mb(peak[ours])} "
          f"({peak[ours] / pixels:.1f} B/pixel); vips {t[theirs]:.2f} s, {mb(peak[theirs])}")
    print(f"      time ratio {t[ours] / t[theirs]:.2f}, peak ratio {peak[ours] / peak[theirs]:.2f}"
          f"   ({target})")
print(f"11. a 4096x4096 RGB photograph (PNG {png_bytes / 1e6:.1f} MB, JPEG {jpg_bytes / 1e6:.1f} MB), "
      f"whole process, medians")
row("decode to luma (score big.png) vs vips colourspace b-w", "score", "vips_grey",
    "target time <= 1.0, peak <= 2")
row("tile 4096x4096 from big.png vs vips grey+float+convsep 32 taps+PNG", "tile_png",
    "vips_tile_png", "target time <= 0.5, <= 16 B/pixel")
row("tile 4096x4096 from big.jpg vs the same from big.jpg", "tile_jpg", "vips_tile_jpg",
    "no target: the issue sets the PNG's; a JPEG decodes whole, through OpenImageIO")
c = "crop_1024"
print(f"   tile --size 1024 (a centre crop) of big.png: {t[c]:.3f} s, {mb(peak[c])} "
      f"({peak[c] / pixels:.1f} B/source pixel)   (target <= 0.3 s)")
import statistics
runs = {}
for line in open("server.txt"):
    name, seconds, idle, hwm = line.split()
    runs.setdefault(name, []).append((float(seconds), int(idle), int(hwm)))
for name, label in (("server_jpg", "big.jpg"), ("server_png", "big.png")):
    r = runs[name]
    secs = statistics.median(x[0] for x in r)
    over = statistics.median((x[2] - x[1]) / 1024 for x in r)
    idle = statistics.median(x[1] / 1024 for x in r)
    print(f"   server, multipart upload of {label} -> its 4096x4096 tile's image, --cache-mb 256, "
          f"fresh server each of {len(r)} runs: {secs:.2f} s, VmHWM {over:.0f} MiB over idle "
          f"({idle:.0f} MiB)   (target <= 2 s, <= 300 MiB)")
PY
