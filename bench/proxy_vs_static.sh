#!/usr/bin/env bash
# nginx in front as the fast path (issue 16, target 2): a cached 512² PNG map through nginx's
# proxy_cache with docker/nginx.conf (run natively as tests/deploy/topology_test.sh does: only its
# addresses and paths rewritten, two replicas sharing one data directory) against the same nginx
# settings serving the same bytes as a static file, and blendtile-server answering directly;
# each driven by `wrk -t1 -c16` in the same run, alternating, RUNS times. Prints the medians of
# requests/s and the ratio proxy_cache / static (target >= 0.8).
#   bench/proxy_vs_static.sh [RUNS] [SECONDS]       default 5 runs of 5 s
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/bench/bench_lib.sh"
bench_ready
source "$root/tests/server_lib.sh"
command -v nginx >/dev/null || PATH="$PATH:/usr/sbin"
runs=${1:-5}
seconds=${2:-5}
server_bin=${SERVER_BIN:-$root/build/server/blendtile-server}

tmp=$(mktemp -d)
chmod 755 "$tmp"  # nginx's workers run as another user
mkdir -p "$tmp/nginx" "$tmp/static" "$tmp/www" && chmod 777 "$tmp/nginx" "$tmp/static"
chmod 755 "$tmp/www"
replicas=() nginx_pids=()
cleanup() {
  stop_pids "${replicas[@]}" "${nginx_pids[@]}"
  rm -rf "$tmp"
}
trap cleanup EXIT
start_server "$tmp/r1.log" "$server_bin" --data-dir "$tmp/data"
r1=$server_url
replicas+=("$server_pid")
start_server "$tmp/r2.log" "$server_bin" --data-dir "$tmp/data"
r2=$server_url
replicas+=("$server_pid")

id=$(curl -sSf -H 'Content-Type: application/json' -d '{"source":"perlin","seed":7}' \
  "$r1/v1/tiles" | jq -r .id)
path="/v1/tiles/$id/map?width=512&height=512"
curl -sSf -o "$tmp/www/map.png" "$r1$path"

base_port=$((20000 + RANDOM % 20000))
proxy_port=$base_port static_port=$((base_port + 1))
temp_paths() {  # DIR: nginx's temporary directories, out of /var/lib/nginx
  printf '  client_body_temp_path %s/body;\n  proxy_temp_path %s/proxy;\n  fastcgi_temp_path %s/fastcgi;\n  uwsgi_temp_path %s/uwsgi;\n  scgi_temp_path %s/scgi;\n' "$1" "$1" "$1" "$1" "$1"
}
# docker/nginx.conf as the topology test rewrites it.
n=$tmp/nginx
sed -e "s|server blendtile-1:8080 |server ${r1#http://} |" \
  -e "s|server blendtile-2:8080 |server ${r2#http://} |" \
  -e "s|^    listen 8080;|    listen 127.0.0.1:$proxy_port;|" \
  -e "s|proxy_cache_path /var/cache/nginx/blendtile |proxy_cache_path $n/cache |" \
  -e "s|access_log /dev/stdout |access_log $n/access.log |" \
  "$root/docker/nginx.conf" | awk -v temp="$(temp_paths "$n")" '{ print } /^http \{/ { print temp }' \
  >"$n/nginx.conf"
grep -qF "listen 127.0.0.1:$proxy_port;" "$n/nginx.conf" && grep -qF "$n/cache" "$n/nginx.conf" || {
  echo "proxy_vs_static: docker/nginx.conf changed shape"; exit 1; }
# The same process, connection and log settings (its own lines above), serving the file.
s=$tmp/static
cat >"$s/nginx.conf" <<NGINX
worker_processes auto;
events { worker_connections 1024; }
http {
$(temp_paths "$s")
  types { image/png png; }
  log_format blendtile '\$remote_addr "\$request" \$status \$body_bytes_sent \$request_time';
  access_log $s/access.log blendtile;
  server {
    listen 127.0.0.1:$static_port;
    location / { root $tmp/www; }
  }
}
NGINX
for d in "$n" "$s"; do
  nginx -p "$d" -c "$d/nginx.conf" -g "daemon off; pid $d/nginx.pid; error_log $d/error.log;" &
  nginx_pids+=($!)
done
proxy="http://127.0.0.1:$proxy_port$path"
static="http://127.0.0.1:$static_port/map.png"
for u in "$proxy" "$static"; do
  for _ in $(seq 50); do curl -sf -o /dev/null "$u" && break; sleep 0.1; done
  cmp <(curl -sSf "$u") "$tmp/www/map.png"
done
[[ $(curl -sS -o /dev/null -w '%header{x-proxy-cache}' "$proxy") == HIT ]] || {
  echo "proxy_vs_static: the map is not served from nginx's cache"; exit 1; }

measure() {
  wrk -t1 -c16 -d"${seconds}s" "$1" | awk '/Requests\/sec/ { print $2 }'
}
measure "$proxy" >/dev/null  # warm-up
: >"$tmp/results"
for run in $(seq "$runs"); do
  p=$(measure "$proxy") s=$(measure "$static") d=$(measure "$r1$path")
  echo "$p $s $d" >>"$tmp/results"
  echo "  run $run: through nginx proxy_cache $p req/s; nginx static $s; blendtile direct $d"
done
python3 - "$tmp/results" <<'PY'
import statistics, sys
rows = [list(map(float, l.split())) for l in open(sys.argv[1])]
p, s, d = (statistics.median(r[i] for r in rows) for i in range(3))
ratios = sorted(r[0] / r[1] for r in rows)
print(f"2. cached 512x512 PNG map, wrk -t1 -c16, medians of {len(rows)} runs (req/s): through nginx "
      f"proxy_cache {p:.0f}, nginx static {s:.0f}, blendtile direct {d:.0f}")
print(f"   ratio proxy_cache/static {p/s:.2f} (same-run ratios {ratios[0]:.2f}-{ratios[-1]:.2f}; "
      f"target >= 0.8); blendtile direct/static {d/s:.2f}")
PY
