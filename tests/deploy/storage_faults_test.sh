#!/usr/bin/env bash
# A full and then a read-only data directory: writes answer 507 and then 503 problems, nothing
# half-written appears, and what is cached or already stored keeps being served. The data
# directory is a 1 MiB tmpfs in a private mount namespace: a user namespace where the kernel
# allows one (no root needed), else root's own mount namespace; where neither can be had (a
# container without CAP_SYS_ADMIN) it prints why and exits 77, which CTest counts as skipped.
#   storage_faults_test.sh SERVER_BIN CLI_BIN
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
server_bin=$(realpath "$1") cli_bin=$(realpath "$2")
if [[ "${IN_NAMESPACE:-}" != 1 ]]; then
  # Each way is tried with a tmpfs mount, which is what the test needs of it.
  probe='d=$(mktemp -d) && mount -t tmpfs -o size=1m probe "$d" && umount "$d"; s=$?; rmdir "$d"; exit $s'
  if unshare --user --map-root-user --mount sh -c "$probe" 2>/dev/null; then
    exec env IN_NAMESPACE=1 unshare --user --map-root-user --mount "$0" "$@"
  elif [[ $(id -u) == 0 ]] && unshare --mount sh -c "$probe" 2>/dev/null; then
    exec env IN_NAMESPACE=1 unshare --mount "$0" "$@"
  fi
  echo "SKIP: no private mount namespace with a tmpfs here (user namespaces refused, and" \
    "$([[ $(id -u) == 0 ]] && echo "root lacks CAP_SYS_ADMIN" || echo "not root")): nothing to test the faults on"
  exit 77
fi
source "$here/../server_lib.sh"
tmp=$(mktemp -d)
data="$tmp/data"
mkdir "$data"
mount -t tmpfs -o size=1m blendtile-test "$data"
server_pid=""
trap 'stop_pids ${server_pid:+"$server_pid"}; umount "$data" 2>/dev/null; rm -rf "$tmp"' EXIT
fail() {
  echo "FAIL: $*"
  tail -n 20 "$tmp/server.log"
  exit 1
}
start_server "$tmp/server.log" "$server_bin" --data-dir "$data"
url=$server_url

post_texture() {  # FILE → status, body in $tmp/answer
  curl -s -o "$tmp/answer" -w '%{http_code}' -H 'Content-Type: image/png' --data-binary @"$1" "$url/v1/textures"
}
post_tile() {  # SEED → status
  curl -s -o "$tmp/answer" -w '%{http_code}' -H 'Content-Type: application/json' \
    -d "{\"source\":\"perlin\",\"seed\":$1,\"width\":64,\"height\":64}" "$url/v1/tiles"
}
expect_problem() {  # STATUS WHAT
  [[ $(jq -r .status "$tmp/answer") == "$1" ]] || fail "$2: the body is not a $1 problem: $(cat "$tmp/answer")"
  if grep -q "$data" "$tmp/answer"; then fail "$2: the problem names the data directory"; fi
}

for seed in 1 2 3; do "$cli_bin" tile --perlin --seed "$seed" --size 64 -o "$tmp/texture$seed.png"; done
[[ $(post_texture "$tmp/texture1.png") == 201 ]] || fail "first upload"
texture=$(jq -r .id "$tmp/answer")
[[ $(post_tile 1) == 201 ]] || fail "first tile"
tile=$(jq -r .id "$tmp/answer")
curl -sSf -o "$tmp/image.png" "$url/v1/tiles/$tile/image"

# Full: the filler takes every free byte.
dd if=/dev/zero of="$data/filler" bs=64k 2>/dev/null || true
[[ $(post_texture "$tmp/texture2.png") == 507 ]] || fail "upload to a full disk: $(cat "$tmp/answer")"
expect_problem 507 "upload to a full disk"
[[ $(post_tile 2) == 507 ]] || fail "tile on a full disk: $(cat "$tmp/answer")"
expect_problem 507 "tile on a full disk"
curl -sSf -o "$tmp/again.png" "$url/v1/tiles/$tile/image" || fail "the cached tile is not served"
cmp -s "$tmp/image.png" "$tmp/again.png" || fail "the cached tile changed"
curl -sSf -o "$tmp/texture-back.png" "$url/v1/textures/$texture" || fail "a stored texture is not served"
cmp -s "$tmp/texture-back.png" "$tmp/texture1.png" || fail "the stored texture changed"
leftovers=$(find "$data" -name '*.tmp' | wc -l)
[[ $leftovers == 0 ]] || fail "$leftovers temporary file(s) left on the full disk"

# Read-only: space again, but no writes at all.
rm "$data/filler"
mount -o remount,ro "$data"
[[ $(post_texture "$tmp/texture3.png") == 503 ]] || fail "upload to a read-only disk: $(cat "$tmp/answer")"
expect_problem 503 "upload to a read-only disk"
[[ $(post_tile 3) == 503 ]] || fail "tile on a read-only disk"
curl -s -o /dev/null -D "$tmp/headers" "$url/v1/tiles" -H 'Content-Type: application/json' \
  -d '{"source":"perlin","seed":4,"width":64,"height":64}'
grep -qi '^retry-after:' "$tmp/headers" || fail "503 without Retry-After"
[[ $(curl -s -o /dev/null -w '%{http_code}' "$url/readyz") == 503 ]] || fail "/readyz on a read-only disk"
curl -sSf -o "$tmp/again.png" "$url/v1/tiles/$tile/image" || fail "the cached tile is not served (read-only)"
cmp -s "$tmp/image.png" "$tmp/again.png" || fail "the cached tile changed (read-only)"
curl -sSf -o /dev/null "$url/v1/textures/$texture" || fail "a stored texture is not served (read-only)"
[[ $(curl -s -o /dev/null -w '%{http_code}' "$url/healthz") == 200 ]] || fail "/healthz"
echo "storage faults: full disk 507, read-only 503 with Retry-After, cached and stored data served"
