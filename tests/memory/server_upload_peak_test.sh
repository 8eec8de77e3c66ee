#!/usr/bin/env bash
# One 16-megapixel multipart upload to a fresh server (`--cache-mb 256`), then its tile's image:
# the server's VmHWM over idle stays within the pipeline's planes and the tile's 8-bit map
# samples (12 bytes per source pixel, docs/design.md §2.12) plus 32 MiB for the request body,
# code and allocator, so no second copy of the decoded plane is held while the tile is made; and
# the image is served from the tile set the upload made (no second generation: one processed
# cache miss each for the tile set, none for the image).
#   server_upload_peak_test.sh CLI_BIN SERVER_BIN
set -euo pipefail
cli=$1
server=$2
source "$(dirname "$0")/../server_lib.sh"
work=$(mktemp -d)
trap 'stop_pids ${server_pid:-}; rm -rf "$work"' EXIT
"$cli" shade --perlin --size 512 --seed 3 --fn marble --width 4096 --height 4096 -o "$work/photo.png"
start_server "$work/log" "$server" --data-dir "$work/data" --cache-mb 256
status_kb() { sed -n "s/^$1:[[:space:]]*\([0-9]*\) kB/\1/p" "/proc/$server_pid/status"; }
misses() {
  curl -sSf "$server_url/metrics" | sed -n 's/^blendtile_cache_misses_total{cache="processed"} //p'
}
sleep 0.5
idle_kb=$(status_kb VmRSS)
id=$(curl -sSf -F "image=@$work/photo.png" "$server_url/v1/tiles" | jq -r .id)
made=$(misses)
curl -sSf -o "$work/tile.png" "$server_url/v1/tiles/$id/image"
after=$(misses)
hwm_kb=$(status_kb VmHWM)
over_mib=$(((hwm_kb - idle_kb) / 1024))
bound_mib=$((4096 * 4096 * 12 / 1048576 + 32))
echo "4096x4096 upload -> tile image: VmHWM $over_mib MiB over idle ($((idle_kb / 1024)) MiB);" \
  "bound $bound_mib MiB; processed misses $made after the upload, $after after the image"
if ((over_mib > bound_mib)); then
  echo "FAIL: VmHWM over the bound"
  exit 1
fi
if ((after != made)); then
  echo "FAIL: the image made the tile set again"
  exit 1
fi
