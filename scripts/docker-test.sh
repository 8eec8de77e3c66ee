#!/usr/bin/env bash
# The container images and the README's first command, for real, with Debian's engine (docker.io)
# and compose (docker-compose). Starts dockerd if none runs (and stops it again at the end), makes
# the debian:bookworm base images locally with debootstrap (no registry is needed), then checks:
#   image   docker/Dockerfile builds; the full and the slim image each become healthy by their own
#           HEALTHCHECK, serve an upload, a tile and a map through the published port, as uid
#           10001; the slim one answers JPEG, TIFF and OpenEXR with a 415 problem; `docker stop`
#           during a large map completes it whole and exits 0; a new container on the same volume
#           serves the same bytes for the same URL.
#   fresh   a bare debian:bookworm container with a clean clone of the commit: `scripts/run.sh`
#           installs, builds and serves /healthz (and starts again in seconds); with --full,
#           `scripts/test.sh` passes there too.
#   compose docker/compose.yaml: nginx and two replicas; a tile made through nginx is served, and
#           after `docker kill` of one replica creations and maps keep succeeding; `down -v`.
# Everything is built from a clean clone of REV (default HEAD), so uncommitted files never count.
#   scripts/docker-test.sh [--full] [--only image|fresh|compose] [--rev REV]
# Exits 77 (skipped) with the reason when no engine can run here (not root, none running).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
full=0 only="" rev=HEAD
while [[ $# -gt 0 ]]; do
  case "$1" in
    --full) full=1 ;;
    --only) only=$2; shift ;;
    --rev) rev=$2; shift ;;
    *) echo "docker-test: unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done
rev=$(git -C "$root" rev-parse --verify "$rev^{commit}")
cache=${BLENDTILE_CACHE_DIR:-/var/cache/blendtile}
run_id=blendtile-test-$$
work=$(mktemp -d "/tmp/$run_id.XXXX")

say() { echo "== $*"; }
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }
fail() {
  echo "FAIL: $*"
  exit 1
}

if [[ $(id -u) == 0 ]]; then
  "$root/scripts/install-deps.sh" --docker
fi
# Debian's client, which speaks the engine's own API version and builds without BuildKit.
docker=/usr/bin/docker
[[ -x $docker ]] || docker=$(command -v docker || true)
[[ -n $docker ]] || { echo "SKIP: no docker client (scripts/install-deps.sh --docker as root)"; exit 77; }

# ---- the engine
started_engine=""
cleanup() {
  set +e
  if [[ -n ${cleanup_compose:-} ]]; then
    "${compose[@]}" down -v --remove-orphans >/dev/null 2>&1
  fi
  for c in $("$docker" ps -aq --filter "label=$run_id" 2>/dev/null); do "$docker" rm -f "$c" >/dev/null; done
  for v in $("$docker" volume ls -q --filter "label=$run_id" 2>/dev/null); do "$docker" volume rm "$v" >/dev/null; done
  if [[ -n $started_engine ]]; then
    kill "$started_engine" 2>/dev/null && wait "$started_engine" 2>/dev/null
  fi
  rm -rf "$work"
}
trap cleanup EXIT

if ! "$docker" info >/dev/null 2>&1; then
  [[ $(id -u) == 0 ]] || { echo "SKIP: no container engine runs, and starting one needs root"; exit 77; }
  command -v dockerd >/dev/null || fail "dockerd is not installed"
  for driver in overlay2 vfs; do
    # No userland proxy: a published port on 127.0.0.1 is then NAT in the kernel, as it is for
    # every other client, not a copy through docker-proxy, whose buffered bytes die with the
    # container (a large map cut short by docker stop although the server had sent it whole).
    dockerd --storage-driver "$driver" --userland-proxy=false >"$work/dockerd.log" 2>&1 &
    started_engine=$!
    for _ in $(seq 60); do
      "$docker" info >/dev/null 2>&1 && break 2
      kill -0 "$started_engine" 2>/dev/null || break
      sleep 0.5
    done
    kill "$started_engine" 2>/dev/null; wait "$started_engine" 2>/dev/null || true
    started_engine=""
    echo "dockerd with $driver did not start: $(tail -n 1 "$work/dockerd.log")"
  done
  if [[ -z $started_engine ]]; then
    echo "SKIP: dockerd cannot start here (no privileges for its storage or namespaces):"
    tail -n 5 "$work/dockerd.log"
    exit 77
  fi
fi
say "engine: $("$docker" version -f 'docker {{.Server.Version}}') storage $("$docker" info -f '{{.Driver}}')${started_engine:+ (started here)}"

# ---- the base images: a minbase bookworm, made once, with this machine's apt sources, apt
# settings (proxies, validity) and extra CA certificates so apt and npm work inside it.
base_images() {
  if "$docker" image inspect debian:bookworm debian:bookworm-slim >/dev/null 2>&1; then return; fi
  local tarball=$cache/bookworm-minbase.tar
  if [[ ! -s $tarball ]]; then
    command -v debootstrap >/dev/null || fail "debootstrap is not installed"
    mkdir -p "$cache"
    local rootfs=$cache/rootfs.tmp start
    rm -rf "$rootfs"
    start=$(now)
    local mirror
    mirror=$(sed -n 's/^URIs: *\([^ ]*\).*/\1/p' /etc/apt/sources.list.d/*.sources 2>/dev/null | head -1)
    debootstrap --variant=minbase bookworm "$rootfs" "${mirror:-http://deb.debian.org/debian}" \
      >"$work/debootstrap.log" 2>&1 || { tail -n 20 "$work/debootstrap.log"; fail "debootstrap"; }
    rm -f "$rootfs/etc/apt/sources.list"
    cp -a /etc/apt/sources.list "$rootfs/etc/apt/" 2>/dev/null || true
    cp -a /etc/apt/sources.list.d/*.sources /etc/apt/sources.list.d/*.list "$rootfs/etc/apt/sources.list.d/" 2>/dev/null || true
    grep -l 'Acquire' /etc/apt/apt.conf.d/* 2>/dev/null | xargs -r cp -t "$rootfs/etc/apt/apt.conf.d/"
    cp -a /usr/local/share/ca-certificates/. "$rootfs/usr/local/share/ca-certificates/" 2>/dev/null || true
    rm -rf "$rootfs"/var/cache/apt/archives/*.deb "$rootfs"/var/lib/apt/lists/*
    tar --numeric-owner -C "$rootfs" --exclude='./dev/*' --exclude='./proc/*' --exclude='./sys/*' \
      -cf "$tarball.tmp" .
    mv "$tarball.tmp" "$tarball"
    rm -rf "$rootfs"
    say "base: debootstrap --variant=minbase bookworm in $(since "$start") s, kept in $tarball"
  fi
  "$docker" import --change 'CMD ["bash"]' "$tarball" debian:bookworm >/dev/null
  "$docker" tag debian:bookworm debian:bookworm-slim
  say "base: debian:bookworm and debian:bookworm-slim imported from $tarball"
}
base_images

# ---- a clean clone of the commit
src=$work/src
git clone -q --no-checkout "$root" "$src"
git -C "$src" cat-file -e "$rev^{commit}" 2>/dev/null || git -C "$src" fetch -q "$root" "$rev"
git -C "$src" checkout -q --detach "$rev"
say "source: a clean clone of $(git -C "$src" log -1 --format='%h %s')"

# curl_to URL ARGS… : status code, body in $work/body.
curl_to() {
  local url=$1
  shift
  curl -s -o "$work/body" -w '%{http_code}' --max-time 120 "$@" "$url"
}
published() {  # CONTAINER → http://127.0.0.1:PORT
  echo "http://$("$docker" port "$1" 8080/tcp | head -1)"
}
wait_healthy() {  # CONTAINER [SECONDS]
  local state
  for _ in $(seq "$((${2:-120} * 2))"); do
    state=$("$docker" inspect -f '{{.State.Health.Status}}' "$1" 2>/dev/null || echo gone)
    [[ $state == healthy ]] && return 0
    [[ $("$docker" inspect -f '{{.State.Running}}' "$1" 2>/dev/null) == true ]] || break
    sleep 0.5
  done
  "$docker" logs --tail 20 "$1"
  fail "$1 did not become healthy (it is ${state})"
}
run_server() {  # NAME IMAGE VOLUME
  "$docker" run -d --name "$1" --label "$run_id" -p 127.0.0.1::8080 -v "$3:/data" "$2" >/dev/null
}
make_volume() { "$docker" volume create --label "$run_id" "$1" >/dev/null; }

# ---- the images
check_image() {  # IMAGE KIND (full|slim)
  local image=$1 kind=$2 name=$run_id-$2 volume=$run_id-$2-data
  make_volume "$volume"
  local start
  start=$(now)
  run_server "$name" "$image" "$volume"
  local url first=""
  url=$(published "$name")
  for _ in $(seq 600); do
    [[ $(curl_to "$url/healthz") == 200 ]] && { first=$(since "$start"); break; }
    sleep 0.05
  done
  [[ -n $first ]] || fail "$kind: /healthz never answered through $url"
  wait_healthy "$name"
  echo "$kind: /healthz answers $first s after docker run, healthy (HEALTHCHECK) after $(since "$start") s"

  local uid
  uid=$("$docker" exec "$name" sh -c 'awk "/^Uid:/ { print \$2 }" /proc/1/status')
  [[ $uid == 10001 ]] || fail "$kind: the server runs as uid $uid"
  "$docker" exec "$name" blendtile tile --perlin --seed 5 --size 128 -o /tmp/texture.png
  "$docker" cp "$name:/tmp/texture.png" "$work/texture.png"
  [[ $(curl_to "$url/v1/textures" -H 'Content-Type: image/png' --data-binary @"$work/texture.png") == 201 ]] ||
    fail "$kind: upload: $(cat "$work/body")"
  [[ $(jq -r .id "$work/body") == $(sha256sum "$work/texture.png" | cut -d' ' -f1) ]] ||
    fail "$kind: the texture's id is not the SHA-256 of its bytes"
  local tile
  [[ $(curl_to "$url/v1/tiles" -H 'Content-Type: application/json' \
    -d '{"source":"perlin","seed":11,"variants":2,"width":256,"height":256}') == 201 ]] ||
    fail "$kind: tile: $(cat "$work/body")"
  tile=$(jq -r .id "$work/body")
  [[ $(curl_to "$url/v1/tiles/$tile/image") == 200 ]] || fail "$kind: tile image"
  [[ $(head -c 8 "$work/body" | od -An -tx1 | tr -d ' \n') == 89504e470d0a1a0a ]] || fail "$kind: the tile is no PNG"
  [[ $(curl_to "$url/v1/tiles/$tile/map?width=1024&height=512") == 200 ]] || fail "$kind: map"
  echo "$kind: uid 10001; upload 201, tile 201, its image and a 1024x512 map 200 through $url"

  if [[ $kind == full ]]; then
    "$docker" exec "$name" blendtile tile --perlin --seed 5 --size 128 -o /tmp/texture.jpg
    "$docker" cp "$name:/tmp/texture.jpg" "$work/texture.jpg"
    [[ $(curl_to "$url/v1/textures" -H 'Content-Type: image/jpeg' --data-binary @"$work/texture.jpg") == 201 ]] ||
      fail "full: JPEG upload: $(cat "$work/body")"
    [[ $(curl_to "$url/v1/tiles/$tile/map?width=256&height=256&format=exr&bits=16") == 200 ]] || fail "full: EXR map"
    echo "full: JPEG upload 201, EXR map 200"
  else
    # Made by the full image's CLI above (check_image full runs first).
    [[ $(curl_to "$url/v1/textures" -H 'Content-Type: image/jpeg' --data-binary @"$work/texture.jpg") == 415 ]] ||
      fail "slim: a JPEG upload was not refused with 415: $(cat "$work/body")"
    [[ $(jq -r .detail "$work/body") == *"no JPEG codec"* ]] || fail "slim: the 415 does not say why: $(cat "$work/body")"
    echo "slim: JPEG upload 415: $(jq -r .detail "$work/body" | cut -c1-60)…"
    local format
    for format in jpeg tiff exr; do
      [[ $(curl_to "$url/v1/tiles/$tile/map?width=256&height=256&format=$format" -D "$work/headers") == 415 ]] ||
        fail "slim: a $format map was not refused with 415: $(cat "$work/body")"
      grep -qi '^content-type: application/problem+json' "$work/headers" || fail "slim: the 415 is no problem"
      [[ $(jq -r .status "$work/body") == 415 ]] || fail "slim: $(cat "$work/body")"
    done
    echo "slim: jpeg, tiff and exr maps 415 problems ($(jq -r .detail "$work/body" | cut -c1-40)…)"
  fi

  # A large map, read at 16 MiB/s from its first byte, so that docker stop arrives while it is
  # being sent; the drain waits up to the write timeout and a second (11 s), well over the 4 s
  # the 64 MiB take. It is made first, so that the read starts at once.
  local big="/v1/tiles/$tile/map?width=8192&height=8192&compression=0"
  curl -sSf -o /dev/null --max-time 300 "$url$big" || fail "$kind: the large map"
  rm -f "$work/big.png" "$work/big.length"
  python3 - "$url$big" "$work/big.png" "$work/big.length" <<'READER' &
import sys, time, urllib.request
with urllib.request.urlopen(sys.argv[1], timeout=120) as answer, open(sys.argv[2], "wb") as out:
    open(sys.argv[3], "w").write(answer.headers["Content-Length"])
    while chunk := answer.read(1 << 20):  # a body cut short raises IncompleteRead
        out.write(chunk)
        out.flush()
        time.sleep(1 / 16)
READER
  local reader=$!
  for _ in $(seq 600); do
    [[ -s $work/big.png ]] && break
    sleep 0.05
  done
  [[ -s $work/big.png ]] || fail "$kind: the large map never started"
  local stopped_at=$(($(stat -c %s "$work/big.png") >> 20))
  "$docker" stop -t 60 "$name" >/dev/null
  wait "$reader" || fail "$kind: the large map was cut by docker stop"
  local length
  length=$(cat "$work/big.length")
  [[ $length == $(stat -c %s "$work/big.png") ]] || fail "$kind: the large map is $(stat -c %s "$work/big.png") of $length bytes"
  ((stopped_at < (length >> 20) / 2)) || fail "$kind: docker stop came after the map was sent (MiB $stopped_at)"
  local code
  code=$("$docker" inspect -f '{{.State.ExitCode}}' "$name")
  [[ $code == 0 ]] || fail "$kind: the server exited $code on docker stop"
  echo "$kind: docker stop at MiB $stopped_at of a $((length >> 20)) MiB map: sent whole, exit 0"

  # A new container on the same volume: the same URL, the same bytes.
  run_server "$name-2" "$image" "$volume"
  url=$(published "$name-2")
  wait_healthy "$name-2"
  curl -sSf -o "$work/big2.png" "$url$big" || fail "$kind: the new container does not serve the map"
  cmp -s "$work/big.png" "$work/big2.png" || fail "$kind: the new container's map differs"
  "$docker" rm -f "$name" "$name-2" >/dev/null
  echo "$kind: a new container on the volume serves the same $((length >> 20)) MiB for the same URL"
}

if [[ -z $only || $only == image ]]; then
  say "image: docker build (full, then slim from the same build stage)"
  start=$(now)
  "$docker" build -q --network host -f "$src/docker/Dockerfile" -t blendtile:latest "$src" >/dev/null ||
    fail "docker build (full)"
  build_full=$(since "$start")
  start=$(now)
  "$docker" build -q --network host -f "$src/docker/Dockerfile" --target slim -t blendtile:slim "$src" >/dev/null ||
    fail "docker build (slim)"
  build_slim=$(since "$start")
  size() { "$docker" image inspect -f '{{.Size}}' "$1" | awk '{ printf "%.0f MB", $1 / 1e6 }'; }
  echo "image: full built in $build_full s ($(size blendtile:latest)), slim in $build_slim s more ($(size blendtile:slim))"
  check_image blendtile:latest full
  check_image blendtile:slim slim
fi

# ---- the README's first command on a new machine
if [[ -z $only || $only == fresh ]]; then
  say "fresh: scripts/run.sh in a bare debian:bookworm container"
  name=$run_id-fresh
  start=$(now)
  # This machine's CA settings for node, as a user here has them.
  "$docker" create --name "$name" --label "$run_id" -w /root/blendtile \
    ${NODE_EXTRA_CA_CERTS:+-e NODE_EXTRA_CA_CERTS="$NODE_EXTRA_CA_CERTS"} \
    debian:bookworm sleep infinity >/dev/null
  "$docker" cp "$src/." "$name:/root/blendtile"
  "$docker" start "$name" >/dev/null
  # The README's command as written: it serves on the container's own 127.0.0.1:8080.
  healthz='exec 3<>/dev/tcp/127.0.0.1/8080 && printf "GET /healthz HTTP/1.0\r\n\r\n" >&3 && grep -q "^HTTP/1.1 200" <&3'
  # No procps in a bare image: the server is found by its executable.
  kill_server='for p in /proc/[0-9]*; do [[ $(readlink $p/exe) == */blendtile-server ]] && kill ${p#/proc/}; done; sleep 1'
  fresh_run() {  # LOG SECONDS → seconds until /healthz answered
    local log=$1 limit=$2 begin
    begin=$(now)
    "$docker" exec -d "$name" bash -c "scripts/run.sh >$log 2>&1; echo exit \$? >>$log"
    for _ in $(seq "$limit"); do
      if "$docker" exec "$name" bash -c "$healthz" 2>/dev/null; then
        since "$begin"
        return 0
      fi
      if "$docker" exec "$name" grep -q '^exit ' "$log"; then break; fi
      sleep 1
    done
    echo "scripts/run.sh did not serve /healthz; the end of its output:" >&2
    "$docker" exec "$name" tail -n 15 "$log" >&2
    return 1
  }
  first=$(fresh_run /root/run1.log 3600) || fail "fresh: the README's first command"
  "$docker" exec "$name" bash -c "$kill_server"
  again=$(fresh_run /root/run2.log 120) || fail "fresh: scripts/run.sh a second time"
  echo "fresh: scripts/run.sh served /healthz after $first s (install, build, start); again after $again s"
  if [[ $full == 1 ]]; then
    say "fresh: scripts/test.sh there (the README's second command)"
    "$docker" exec "$name" bash -c "$kill_server"
    start=$(now)
    "$docker" exec "$name" bash -c 'scripts/test.sh >/root/test.log 2>&1' ||
      { "$docker" exec "$name" tail -n 60 /root/test.log; fail "fresh: scripts/test.sh"; }
    "$docker" exec "$name" grep -E 'tests passed|Skipped|\*\*\*Skipped' /root/test.log | tail -n 12
    echo "fresh: scripts/test.sh passed in $(since "$start") s"
  fi
  "$docker" rm -f "$name" >/dev/null
fi

# ---- compose: nginx and two replicas
if [[ -z $only || $only == compose ]]; then
  say "compose: docker-compose -f docker/compose.yaml up --build"
  port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  export BLENDTILE_PUBLISH=127.0.0.1:$port
  project=$run_id
  # compose builds with the docker on PATH: the same client as above, so it finds the layers.
  compose=(env PATH="$(dirname "$docker"):$PATH" docker-compose -p "$project" -f "$src/docker/compose.yaml")
  # The nginx image's packages come through the host's network, as every build here; compose then
  # finds both images' layers in the cache.
  "$docker" build -q --network host -f "$src/docker/nginx.Dockerfile" -t blendtile-nginx:latest "$src/docker" >/dev/null ||
    fail "docker build (nginx)"
  cleanup_compose=1
  start=$(now)
  "${compose[@]}" up --build -d >"$work/compose.log" 2>&1 || { tail -n 30 "$work/compose.log"; fail "compose up"; }
  url=http://127.0.0.1:$port
  up=""
  for _ in $(seq 240); do
    [[ $(curl_to "$url/healthz") == 200 ]] && { up=$(since "$start"); break; }
    sleep 0.5
  done
  [[ -n $up ]] || { "${compose[@]}" logs --tail 20; fail "compose: nothing answers on $url"; }
  echo "compose: nginx answers on $url $up s after up --build"
  [[ $(curl_to "$url/v1/tiles" -H 'Content-Type: application/json' \
    -d '{"source":"perlin","seed":21,"width":128,"height":128}') == 201 ]] || fail "compose: tile: $(cat "$work/body")"
  tile=$(jq -r .id "$work/body")
  [[ $(curl_to "$url/v1/tiles/$tile/image") == 200 ]] || fail "compose: the tile's image"
  echo "compose: a tile made through nginx is served"
  victim=$("${compose[@]}" ps -q blendtile-1)
  "$docker" kill "$victim" >/dev/null
  for seed in $(seq 100 119); do
    [[ $(curl_to "$url/v1/tiles" -H 'Content-Type: application/json' \
      -d "{\"source\":\"perlin\",\"seed\":$seed,\"width\":64,\"height\":64}") =~ ^20[01]$ ]] ||
      fail "compose: creation $seed after docker kill: $(cat "$work/body")"
    id=$(jq -r .id "$work/body")
    [[ $(curl_to "$url/v1/tiles/$id/map?width=256&height=256") == 200 ]] ||
      fail "compose: map $seed after docker kill: $(head -c 300 "$work/body")"
  done
  echo "compose: after docker kill of blendtile-1, 20 creations and 20 maps through nginx succeeded"
  "${compose[@]}" down -v >"$work/compose-down.log" 2>&1 || fail "compose down -v"
  cleanup_compose=""
  left=$("$docker" ps -aq --filter "label=com.docker.compose.project=$project")
  left+=$("$docker" volume ls -q --filter "label=com.docker.compose.project=$project")
  [[ -z $left ]] || fail "compose: down -v left $left"
  echo "compose: down -v removed the containers, the network and both volumes"
fi
echo "docker-test: all passed"
