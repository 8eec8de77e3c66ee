#!/usr/bin/env bash
# docker/compose.yaml's topology, natively: nginx (with docker/nginx.conf, only its addresses and
# paths rewritten) in front of two blendtile-server replicas sharing one data directory.
# Uploads through nginx, reads from each replica directly, kills one, keeps going through nginx.
#   topology_test.sh SERVER_BIN CLI_BIN NGINX_CONF
set -euo pipefail
source "$(dirname "$0")/../server_lib.sh"
server_bin=$1 cli_bin=$2 nginx_conf=$3
command -v nginx >/dev/null || PATH="$PATH:/usr/sbin"

tmp=$(mktemp -d)
chmod 755 "$tmp"  # nginx's workers run as nobody when the test runs as root
mkdir -p "$tmp/nginx" "$tmp/data"
chmod 777 "$tmp/nginx"
replicas=()
nginx_pid=""
cleanup() {
  stop_pids "${replicas[@]}" ${nginx_pid:+"$nginx_pid"}
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*"
  for f in "$tmp"/r*.log "$tmp"/nginx/*.log; do echo "--- $f"; tail -n 30 "$f"; done
  exit 1
}

start_server "$tmp/r1.log" "$server_bin" --data-dir "$tmp/data"
r1=$server_url
replicas+=("$server_pid")
start_server "$tmp/r2.log" "$server_bin" --data-dir "$tmp/data"
r2=$server_url
replicas+=("$server_pid")
declare -A pid_of=(["${r1#http://}"]=${replicas[0]} ["${r2#http://}"]=${replicas[1]})

# The compose file's config with loopback addresses and the test's own paths. Every rewrite must
# apply, so a change to docker/nginx.conf that this test no longer covers fails here.
generate_config() {  # PORT
  local n="$tmp/nginx" rewritten="$tmp/nginx/nginx.conf"
  sed -e "s|server blendtile-1:8080 |server ${r1#http://} |" \
    -e "s|server blendtile-2:8080 |server ${r2#http://} |" \
    -e "s|^    listen 8080;|    listen 127.0.0.1:$1;|" \
    -e "s|proxy_cache_path /var/cache/nginx/blendtile |proxy_cache_path $n/cache |" \
    -e "s|access_log /dev/stdout |access_log $n/access.log |" \
    -e "s|^http {|http {\n  client_body_temp_path $n/body;\n  proxy_temp_path $n/proxy;\n  fastcgi_temp_path $n/fastcgi;\n  uwsgi_temp_path $n/uwsgi;\n  scgi_temp_path $n/scgi;|" \
    "$nginx_conf" >"$rewritten"
  for want in "server ${r1#http://} " "server ${r2#http://} " "listen 127.0.0.1:$1;" \
    "proxy_cache_path $n/cache " "access_log $n/access.log " "client_body_temp_path $n/body;"; do
    grep -qF "$want" "$rewritten" || fail "docker/nginx.conf changed shape: no '$want' after rewriting"
  done
}

# nginx needs a fixed port: try a few free-looking ones until one binds.
for _ in 1 2 3 4 5; do
  port=$((20000 + RANDOM % 30000))
  (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null && continue  # someone listens there
  generate_config "$port"
  nginx -t -q -p "$tmp/nginx" -c "$tmp/nginx/nginx.conf" -g "pid $tmp/nginx/nginx.pid; error_log $tmp/nginx/error.log notice;" \
    || fail "nginx -t refused the generated config"
  nginx -p "$tmp/nginx" -c "$tmp/nginx/nginx.conf" \
    -g "daemon off; pid $tmp/nginx/nginx.pid; error_log $tmp/nginx/error.log notice;" &
  nginx_pid=$!
  front="http://127.0.0.1:$port"
  for _ in $(seq 50); do
    curl -sf -o /dev/null "$front/healthz" && break 2
    kill -0 "$nginx_pid" 2>/dev/null || break
    sleep 0.1
  done
  stop_pids "$nginx_pid"
  nginx_pid=""
done
[[ -n "$nginx_pid" ]] || fail "nginx did not start"
echo "nginx $front in front of $r1 and $r2"

# Upload and create through nginx.
"$cli_bin" tile --perlin --seed 3 --size 96 -o "$tmp/texture.png"
texture=$(curl -sSf -H 'Content-Type: image/png' --data-binary @"$tmp/texture.png" "$front/v1/textures" | jq -r .id)
[[ $texture =~ ^[0-9a-f]{64}$ ]] || fail "upload through nginx gave no id: $texture"
tile=$(curl -sSf -H 'Content-Type: application/json' \
  -d "{\"source\":\"texture\",\"texture\":\"$texture\",\"width\":64,\"height\":64,\"variants\":3,\"border\":8}" \
  "$front/v1/tiles" | jq -r .id)
[[ $tile =~ ^[0-9a-f]{32}$ ]] || fail "tile creation through nginx gave no id: $tile"

# Each replica serves what went in through the other or through nginx, byte for byte.
for r in "$r1" "$r2"; do
  curl -sSf -o "$tmp/back.png" "$r/v1/textures/$texture" || fail "$r does not serve the texture"
  cmp -s "$tmp/back.png" "$tmp/texture.png" || fail "$r serves other bytes for the texture"
  curl -sSf -o "$tmp/tile-${r##*:}.png" "$r/v1/tiles/$tile/map?width=256&height=256" ||
    fail "$r does not serve the tile's map"
done
curl -sSf -o "$tmp/tile-front.png" "$front/v1/tiles/$tile/map?width=256&height=256"
cmp -s "$tmp/tile-${r1##*:}.png" "$tmp/tile-${r2##*:}.png" || fail "the replicas' maps differ"
cmp -s "$tmp/tile-front.png" "$tmp/tile-${r1##*:}.png" || fail "nginx's map differs from the replicas'"

# nginx keeps immutable responses: the same URL again is a cache hit.
cache=$(curl -sSf -o /dev/null -D - "$front/v1/tiles/$tile/map?width=256&height=256" | tr -d '\r' |
  sed -n 's/^[Xx]-[Pp]roxy-[Cc]ache: //p')
[[ $cache == HIT ]] || fail "second identical request was not an nginx cache hit: '$cache'"

# The request id nginx makes goes to the replica and comes back; a client's own is kept.
id=$(curl -sSf -o /dev/null -D - "$front/v1/tiles/$tile" | tr -d '\r' | sed -n 's/^[Xx]-[Rr]equest-[Ii]d: //p')
[[ $id =~ ^[0-9a-f]{32}$ ]] || fail "no request id from nginx: '$id'"
# Access lines reach the log within 200 ms (the server flushes them in batches).
for _ in $(seq 30); do grep -q "$id" "$tmp/r1.log" "$tmp/r2.log" && break; sleep 0.1; done
grep -q "$id" "$tmp/r1.log" "$tmp/r2.log" || fail "request id $id is in neither replica's log"
id=$(curl -sSf -o /dev/null -D - -H 'X-Request-Id: build-42.a' "$front/v1/tiles/$tile" | tr -d '\r' |
  sed -n 's/^[Xx]-[Rr]equest-[Ii]d: //p')
[[ $id == build-42.a ]] || fail "the client's request id was not kept: '$id'"

# Consistent hashing: every request about one tile went to one replica.
for x in 0 64 128 192; do
  curl -sSf -o /dev/null "$front/v1/tiles/$tile/map?width=128&height=128&x=$x"
done
mapfile -t upstreams < <(grep "/v1/tiles/$tile" "$tmp/nginx/access.log" | sed -n 's/.*upstream=\([^ ]*\).*/\1/p' |
  grep -v '^-$' | sort -u)
[[ ${#upstreams[@]} -eq 1 ]] || fail "requests for one tile went to ${#upstreams[@]} replicas: ${upstreams[*]}"
owner=${upstreams[0]}
echo "tile $tile lives on $owner"

# A bigger body than the servers accept is refused by nginx itself.
# (nginx may answer before curl has sent it all: the pipe's early end is no failure.)
status=$(head -c $((33 << 20)) /dev/zero | curl -s -o /dev/null -w '%{http_code}' \
  -H 'Content-Type: image/png' --data-binary @- "$front/v1/textures" || true)
[[ $status == 413 ]] || fail "a 33 MiB upload through nginx gave $status, not 413"

# Kill the tile's replica: nginx moves its requests to the other, new responses included.
kill -9 "${pid_of[$owner]}"
wait "${pid_of[$owner]}" 2>/dev/null || true
ok=0
for i in $(seq 12); do
  code=$(curl -s -o "$tmp/after.png" -w '%{http_code}' "$front/v1/tiles/$tile/map?width=128&height=128&seed=$i")
  [[ $code == 200 ]] && ok=$((ok + 1))
done
[[ $ok -eq 12 ]] || fail "after killing $owner only $ok of 12 new maps through nginx succeeded"
for seed in 11 12 13 14 15 16; do
  created=$(curl -sS -o /dev/null -w '%{http_code}' -H 'Content-Type: application/json' \
    -d "{\"source\":\"perlin\",\"seed\":$seed,\"width\":64,\"height\":64}" "$front/v1/tiles")
  [[ $created == 201 ]] || fail "creating a tile after the kill gave $created"
done
code=$(curl -s -o /dev/null -w '%{http_code}' -H 'Content-Type: image/png' \
  --data-binary @"$tmp/texture.png" "$front/v1/textures")
[[ $code == 200 ]] || fail "uploading a known texture after the kill gave $code"
echo "topology test: replicas agree byte for byte; after killing $owner, 12 maps, 6 tiles and 1 upload succeeded through nginx"
