#!/usr/bin/env bash
# Cached serving (issue targets 3 and 7): one 512² PNG map served by blendtile-server from its
# response cache and the same bytes served by nginx from disk, each driven by `wrk -t1 -c16` in
# the same run, alternating, RUNS times; prints the medians of requests/s and of p99 latency and
# their ratios, and the server's resident memory under that load against its cache bound.
#   bench/serve_vs_nginx.sh [RUNS] [SECONDS]       default 5 runs of 5 s
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/tests/server_lib.sh"
runs=${1:-5}
seconds=${2:-5}
server_bin=${SERVER_BIN:-$root/build/server/blendtile-server}
cache_mb=64

tmp=$(mktemp -d)
chmod 755 "$tmp"  # nginx's workers run as another user
server_pid="" nginx_pid=""
trap 'stop_pids ${server_pid:+"$server_pid"}; [[ -n "$nginx_pid" ]] && kill "$nginx_pid" 2>/dev/null; rm -rf "$tmp"' EXIT
start_server "$tmp/server.log" "$server_bin" --data-dir "$tmp/data" --cache-mb "$cache_mb"
id=$(curl -sSf -H 'Content-Type: application/json' -d '{"source":"perlin","seed":7}' \
  "$server_url/v1/tiles" | jq -r .id)
path="/v1/tiles/$id/map?width=512&height=512"
mkdir -p "$tmp/www" && chmod 755 "$tmp/www"
curl -sSf -o "$tmp/www/map.png" "$server_url$path"
[[ $(curl -sS -o /dev/null -w '%header{x-cache}' "$server_url$path") == hit ]] || {
  echo "serve_vs_nginx: the map is not served from the cache"; exit 1; }
bytes=$(stat -c %s "$tmp/www/map.png")

port=$((20000 + RANDOM % 20000))
cat >"$tmp/nginx.conf" <<NGINX
worker_processes auto;
pid $tmp/nginx.pid;
error_log $tmp/nginx-error.log;
events { worker_connections 1024; }
http {
  access_log off;
  sendfile on;
  tcp_nopush on;
  keepalive_requests 100000;
  types { image/png png; }
  client_body_temp_path $tmp/nginx-body;
  proxy_temp_path $tmp/nginx-proxy;
  fastcgi_temp_path $tmp/nginx-fastcgi;
  uwsgi_temp_path $tmp/nginx-uwsgi;
  scgi_temp_path $tmp/nginx-scgi;
  server {
    listen 127.0.0.1:$port;
    location / { root $tmp/www; }
  }
}
NGINX
nginx -c "$tmp/nginx.conf" -g 'daemon off;' &
nginx_pid=$!
for _ in $(seq 50); do curl -sf -o /dev/null "http://127.0.0.1:$port/map.png" && break; sleep 0.1; done
cmp <(curl -sSf "http://127.0.0.1:$port/map.png") "$tmp/www/map.png"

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

measure "$server_url$path" >/dev/null  # warm-up
peak_rss=0
: >"$tmp/results"
for run in $(seq "$runs"); do
  read -r b_rps b_p99 < <(measure "$server_url$path")
  r=$(rss_kib); ((r > peak_rss)) && peak_rss=$r
  read -r n_rps n_p99 < <(measure "http://127.0.0.1:$port/map.png")
  echo "$b_rps $b_p99 $n_rps $n_p99" >>"$tmp/results"
  echo "  run $run: blendtile $b_rps req/s p99 ${b_p99} ms; nginx $n_rps req/s p99 ${n_p99} ms"
done
python3 - "$tmp/results" "$bytes" "$peak_rss" "$cache_mb" <<'PY'
import statistics, sys
rows = [list(map(float, l.split())) for l in open(sys.argv[1])]
bytes_, peak_kib, cache_mb = int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
med = [statistics.median(r[i] for r in rows) for i in range(4)]
print(f"cached {bytes_}-byte 512x512 PNG map, wrk -t1 -c16, medians of {len(rows)} runs:")
print(f"  blendtile {med[0]:.0f} req/s, p99 {med[1]:.2f} ms; nginx {med[2]:.0f} req/s, p99 {med[3]:.2f} ms")
print(f"  ratio requests/s blendtile/nginx = {med[0]/med[2]:.2f}   (target >= 0.8)")
print(f"  ratio p99 blendtile/nginx = {med[1]/med[3]:.2f}   (target <= 2)")
print(f"  server resident memory under this load: {peak_kib/1024:.0f} MiB; cache bound {cache_mb} MiB"
      f" + 64 MiB = {cache_mb + 64} MiB")
PY
