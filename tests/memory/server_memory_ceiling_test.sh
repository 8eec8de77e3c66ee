#!/usr/bin/env bash
# The server's documented memory ceiling (blendtile_memory_ceiling_bytes: the generations' byte
# budget, the caches and a fixed margin, docs/design.md §4.2) holds while as many 16-megapixel
# multipart uploads as the workers and the queue take at once each make a tile: VmHWM stays under
# the ceiling plus the request bodies held.
#   server_memory_ceiling_test.sh CLI_BIN SERVER_BIN
set -euo pipefail
cli=$1
server=$2
source "$(dirname "$0")/../server_lib.sh"
work=$(mktemp -d)
trap 'stop_pids ${server_pid:-}; rm -rf "$work"' EXIT
workers=2 queue=2
uploads=$((workers + queue))
for i in $(seq "$uploads"); do
  "$cli" shade --perlin --size 512 --seed "$i" --fn marble --width 4096 --height 4096 \
    -o "$work/photo$i.png"
done
start_server "$work/log" "$server" --data-dir "$work/data" --generation-workers "$workers" \
  --generation-queue "$queue" --cache-mb 256
status_kb() { sed -n "s/^$1:[[:space:]]*\([0-9]*\) kB/\1/p" "/proc/$server_pid/status"; }
idle_kb=$(status_kb VmRSS)
pids=()
start=$(date +%s.%N)
for i in $(seq "$uploads"); do
  curl -sS -o "$work/out$i.json" -w '%{http_code}\n' -F "image=@$work/photo$i.png" \
    "$server_url/v1/tiles" >"$work/code$i" &
  pids+=($!)
done
for pid in "${pids[@]}"; do wait "$pid"; done
end=$(date +%s.%N)
for i in $(seq "$uploads"); do
  code=$(cat "$work/code$i")
  if [[ $code != 201 ]]; then
    echo "FAIL: upload $i answered $code: $(cat "$work/out$i.json")"
    exit 1
  fi
done
hwm_kb=$(status_kb VmHWM)
ceiling=$(curl -sSf "$server_url/metrics" | sed -n 's/^blendtile_memory_ceiling_bytes //p')
bodies=0
for i in $(seq "$uploads"); do bodies=$((bodies + $(stat -c %s "$work/photo$i.png"))); done
echo "$uploads concurrent 4096x4096 uploads -> tiles in $(echo "$end - $start" | bc) s:" \
  "VmHWM $((hwm_kb / 1024)) MiB (idle $((idle_kb / 1024)) MiB); ceiling $((ceiling >> 20)) MiB" \
  "+ bodies $((bodies >> 20)) MiB"
if ((hwm_kb * 1024 > ceiling + bodies)); then
  echo "FAIL: VmHWM over the documented ceiling"
  exit 1
fi
