#!/usr/bin/env bash
# Cached serving (issue targets 3 and 7): one 512² PNG map served by blendtile-server from its
# response cache and the same bytes served by nginx from disk, each driven by `wrk -t1 -c16` in
# the same run, alternating, RUNS times; prints the medians of requests/s and of p99 latency and
# their ratios, and the server's resident memory under that load against its cache bound. nginx
# runs twice: tuned (no access log, unlimited keep-alive) and with Debian's default settings
# (access log, keepalive_requests 1000); and cpp-httplib's floor (bench/httplib_floor.cc, a
# server that only answers with the bytes) shows how much of the gap is the library's.
#   bench/serve_vs_nginx.sh [RUNS] [SECONDS]       default 5 runs of 5 s
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/bench/bench_lib.sh"
bench_ready
source "$root/tests/server_lib.sh"
runs=${1:-5}
seconds=${2:-5}
server_bin=${SERVER_BIN:-$root/build/server/blendtile-server}
cache_mb=64

tmp=$(mktemp -d)
chmod 755 "$tmp"  # nginx's workers run as another user
floor_bin=${FLOOR_BIN:-$root/build/bench/blendtile_httplib_floor}
server_pid="" nginx_pids=() floor_pid=""
cleanup() {
  stop_pids ${server_pid:+"$server_pid"} ${floor_pid:+"$floor_pid"}
  for p in "${nginx_pids[@]}"; do kill "$p" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT
start_server "$tmp/server.log" "$server_bin" --data-dir "$tmp/data" --cache-mb "$cache_mb"
id=$(curl -sSf -H 'Content-Type: application/json' -d '{"source":"perlin","seed":7}' \
  "$server_url/v1/tiles" | jq -r .id)
path="/v1/tiles/$id/map?width=512&height=512"
mkdir -p "$tmp/www" && chmod 755 "$tmp/www"
curl -sSf -o "$tmp/www/map.png" "$server_url$path"
[[ $(curl -sS -o /dev/null -w '%header{x-cache}' "$server_url$path") == hit ]] || {
  echo "serve_vs_nginx: the map is not served from the cache"; exit 1; }
bytes=$(stat -c %s "$tmp/www/map.png")

base_port=$((20000 + RANDOM % 20000))
# start_nginx NAME PORT SETTINGS: nginx serving $tmp/www on PORT with SETTINGS in its http block.
start_nginx() {
  cat >"$tmp/nginx-$1.conf" <<NGINX
worker_processes auto;
pid $tmp/nginx-$1.pid;
error_log $tmp/nginx-$1-error.log;
events { worker_connections 768; }
http {
  sendfile on;
  tcp_nopush on;
  $3
  types { image/png png; }
  client_body_temp_path $tmp/nginx-body;
  proxy_temp_path $tmp/nginx-proxy;
  fastcgi_temp_path $tmp/nginx-fastcgi;
  uwsgi_temp_path $tmp/nginx-uwsgi;
  scgi_temp_path $tmp/nginx-scgi;
  server {
    listen 127.0.0.1:$2;
    location / { root $tmp/www; }
  }
}
NGINX
  nginx -c "$tmp/nginx-$1.conf" -g 'daemon off;' &
  nginx_pids+=($!)
}
touch "$tmp/access.log" && chmod 666 "$tmp/access.log"
start_nginx tuned "$base_port" "access_log off; keepalive_requests 100000;"
start_nginx default "$((base_port + 1))" "access_log $tmp/access.log;"
"$floor_bin" "$tmp/www/map.png" "$((base_port + 2))" &
floor_pid=$!
tuned="http://127.0.0.1:$base_port/map.png"
default="http://127.0.0.1:$((base_port + 1))/map.png"
floor="http://127.0.0.1:$((base_port + 2))/map.png"
for u in "$tuned" "$default" "$floor"; do
  for _ in $(seq 50); do curl -sf -o /dev/null "$u" && break; sleep 0.1; done
  cmp <(curl -sSf "$u") "$tmp/www/map.png"
done

# wrk's requests/s and p99 (ms) for URL.
measure() {
  wrk -t1 -c16 -d"${seconds}s" --latency "$1" |
    awk '/Requests\/sec/ { rps = $2 }
         $1 == "99%" { v = $2; if (v ~ /us$/) { sub(/us/, "", v); v /= 1000 }
                       else if (v ~ /ms$/) { sub(/ms/, "", v) } else { sub(/s/, "", v); v *= 1000 }
                       p99 = v }
         END { print rps, p99 }'
}
rss_kib() { awk '/^VmRSS:/ { print $2 }' "/proc/$server_pid/status"; }

# Issue target 6c the way a script asks, one curl (and one connection) per request: the first map
# of each of 30 tiles made before, against the same maps again from the cache (medians). A default
# tile set holds some 640 KiB (source, tile, the tile's 8-bit map samples): 30 fit the processed
# cache of this 64 MiB server, where more would time the tiles' generation again, not their maps.
tile_ids=()
for seed in $(seq 1001 1030); do
  tile_ids+=("$(curl -sSf -H 'Content-Type: application/json' -d "{\"source\":\"perlin\",\"seed\":$seed}" \
    "$server_url/v1/tiles" | jq -r .id)")
done
time_maps() {
  for tile in "${tile_ids[@]}"; do
    curl -sSf -o /dev/null -w '%{time_total}\n' "$server_url/v1/tiles/$tile/map?width=512&height=512"
  done | sort -n | awk '{ t[NR] = $1 } END { print t[int((NR + 1) / 2)] * 1e6 }'
}
cold_us=$(time_maps)
cached_us=$(time_maps)

measure "$server_url$path" >/dev/null  # warm-up
peak_rss=0
: >"$tmp/results"
for run in $(seq "$runs"); do
  read -r b_rps b_p99 < <(measure "$server_url$path")
  r=$(rss_kib); ((r > peak_rss)) && peak_rss=$r
  read -r t_rps t_p99 < <(measure "$tuned")
  read -r d_rps d_p99 < <(measure "$default")
  read -r f_rps f_p99 < <(measure "$floor")
  echo "$b_rps $b_p99 $t_rps $t_p99 $d_rps $d_p99 $f_rps $f_p99" >>"$tmp/results"
  echo "  run $run: blendtile $b_rps req/s (p99 $b_p99 ms); nginx tuned $t_rps ($t_p99);" \
    "nginx default $d_rps ($d_p99); httplib floor $f_rps ($f_p99)"
done
python3 - "$tmp/results" "$bytes" "$peak_rss" "$cache_mb" "$cold_us" "$cached_us" <<'PY'
import statistics, sys
rows = [list(map(float, l.split())) for l in open(sys.argv[1])]
bytes_, peak_kib, cache_mb = int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
cold, cached = float(sys.argv[5]), float(sys.argv[6])
m = [statistics.median(r[i] for r in rows) for i in range(8)]
print(f"3. cached {bytes_}-byte 512x512 PNG map, wrk -t1 -c16, medians of {len(rows)} runs (req/s, p99 ms):")
print(f"   blendtile {m[0]:.0f}, {m[1]:.2f}; nginx tuned {m[2]:.0f}, {m[3]:.2f}; "
      f"nginx default settings {m[4]:.0f}, {m[5]:.2f}; cpp-httplib floor {m[6]:.0f}, {m[7]:.2f}")
print(f"   ratio req/s blendtile/nginx: tuned {m[0]/m[2]:.2f}, default settings {m[0]/m[4]:.2f}"
      f" (target >= 0.8); p99 ratio: tuned {m[1]/m[3]:.2f}, default {m[1]/m[5]:.2f} (target <= 2)")
print(f"   blendtile/cpp-httplib floor = {m[0]/m[6]:.2f}; floor/nginx tuned = {m[6]/m[2]:.2f}")
print(f"6c. 512² map with curl, one connection per request (medians of 30): a new tile's first "
      f"{cold/1000:.2f} ms, cached {cached/1000:.2f} ms; ratio {cold/cached:.1f} (target <= 5)")
print(f"7. server resident memory under this load: {peak_kib/1024:.0f} MiB; cache bound {cache_mb} MiB"
      f" + 64 MiB = {cache_mb + 64} MiB")
PY
