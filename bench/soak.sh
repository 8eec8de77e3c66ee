#!/usr/bin/env bash
# Soak: bench/soak.lua's mixed load (cached and new maps, new tiles, uploads, blends, bad
# requests) at 32 connections for SECONDS against one server with a 64 MiB cache. Fails on a
# 5xx other than 503 shedding, a socket error, a crash, the memory outside the caches growing by
# 8% of the resident memory or more (median of the last quarter against the second quarter's),
# resident memory peaking over the cache bound plus 64 MiB, or a cache over its bound. Prints the
# figures. Runs under 180 s judge growth on windows shorter than the memory's own minute-long swing.
#   bench/soak.sh [SECONDS] [SERVER_BIN] [CLI_BIN]     default 600 s, the Release build
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/tests/server_lib.sh"
seconds=${1:-600}
server_bin=${2:-$root/build/server/blendtile-server}
cli_bin=${3:-$root/build/cli/blendtile}
command -v wrk >/dev/null || "$root/scripts/install-deps.sh" >/dev/null
[[ -x "$server_bin" ]] || "$root/scripts/build.sh" "$root/build" >/dev/null

tmp=$(mktemp -d)
server_pid="" sampler=""
trap 'stop_pids ${sampler:+"$sampler"} ${server_pid:+"$server_pid"}; rm -rf "$tmp"' EXIT
cache_mb=64
start_server "$tmp/server.log" "$server_bin" --data-dir "$tmp/data" --cache-mb "$cache_mb"
url=$server_url

tiles=()
for seed in 1 2 3 4; do
  tiles+=("$(curl -sSf -H 'Content-Type: application/json' \
    -d "{\"source\":\"perlin\",\"seed\":$seed,\"width\":128,\"height\":128,\"variants\":3}" \
    "$url/v1/tiles" | jq -r .id)")
done
textures=()
for seed in 5 6; do
  "$cli_bin" tile --perlin --seed "$seed" --size 128 -o "$tmp/texture$seed.png"
  textures+=("$(curl -sSf -H 'Content-Type: image/png' --data-binary @"$tmp/texture$seed.png" \
    "$url/v1/textures" | jq -r .id)")
done

# bench/soak.lua's mix over CONNECTIONS for SECONDS, wrk's report on stdout.
run_mix() {  # CONNECTIONS SECONDS
  SOAK_TILES=$(IFS=,; echo "${tiles[*]}") SOAK_TEXTURES=$(IFS=,; echo "${textures[*]}") \
    SOAK_PNG="$tmp/texture5.png" \
    wrk -t2 -c"$1" -d"$2s" --timeout 10s -s "$root/bench/soak.lua" "$url"
}

# Warm-up: the same mix over 256 connections for 30 s, so that every one of the server's 256 HTTP
# threads has served all of it, rare requests too. A thread keeps some 30-40 KiB resident (stack,
# allocator caches) once used; the pool filling up during the run would look like growth (steps
# of 6-10 MiB after a 10 s warm-up), and is the pool's size instead.
run_mix 256 30 >/dev/null

# Every second: resident memory and the bytes the caches hold (KiB each), for the flatness check.
(while kill -0 "$server_pid" 2>/dev/null; do
  rss_kib=$(awk '/^VmRSS:/ { print $2 }' "/proc/$server_pid/status" 2>/dev/null) || true
  cache_kib=$(curl -sf --max-time 2 "$url/metrics" |
    awk '/^blendtile_cache_bytes\{/ { sum += $2; n++ } END { if (n) printf "%d", sum / 1024 }') || true
  [[ -n $rss_kib && -n $cache_kib ]] && echo "$rss_kib $cache_kib"
  sleep 1
done) >"$tmp/memory.txt" &
sampler=$!

echo "soak: ${seconds} s, 32 connections, against $url"
run_mix 32 "$seconds" >"$tmp/wrk.txt"
curl -sSf -o "$tmp/metrics.txt" "$url/metrics"
kill -0 "$server_pid" || { echo "FAIL: the server died"; tail -n 30 "$tmp/server.log"; exit 1; }
stop_pids "$sampler"
sampler=""

status=0
fail() { echo "FAIL: $*"; status=1; }
sed -n 's/^status \([0-9]*\) \([0-9]*\)$/\1 \2/p' "$tmp/wrk.txt" | sort -n >"$tmp/statuses.txt"
requests=$(sed -n 's/^requests //p' "$tmp/wrk.txt")
errors=$(sed -n 's/^socket_errors //p' "$tmp/wrk.txt")
echo "requests $requests ($((requests / seconds))/s), socket errors $errors," \
  "p50 $(sed -n 's/^latency_p50_ms //p' "$tmp/wrk.txt") ms, p99 $(sed -n 's/^latency_p99_ms //p' "$tmp/wrk.txt") ms"
echo "statuses: $(tr '\n' ' ' <"$tmp/statuses.txt" | sed 's/\([0-9]*\) \([0-9]*\) /\1×\2  /g')"
[[ $errors == 0 ]] || fail "$errors socket errors"
while read -r code count; do
  if ((code >= 500 && code != 503)); then fail "$count responses with status $code"; fi
done <"$tmp/statuses.txt"
for want in 200 201 400 405 422; do
  grep -q "^$want " "$tmp/statuses.txt" || fail "no $want at all: the mix did not run"
done

# Memory. The caches fill up during the run (by design, up to their byte bound), so growth is
# measured on what lies outside them, resident memory minus the caches' bytes: its median over
# the last quarter less its median over the second quarter, as a share of the resident memory
# then. A leak moves the whole level; a transient peak (a few large renders at once, +3-5 MiB for
# a second or two) does not move a median. Without a leak this moved by up to 3.8 % in 180 s runs
# (the heaps settle over the first minutes); 8 % of some 100 MiB over the 90 s between the two
# windows is a leak of about 10 bytes per request at 9,000 requests/s. Bound: the resident peak
# within the cache bound plus 64 MiB.
mapfile -t samples <"$tmp/memory.txt"
n=${#samples[@]}
((n >= 8)) || { echo "FAIL: only $n memory samples"; exit 1; }
median_kib() {  # COLUMN FIRST END: a column's median (rss, cache, outside) over samples[FIRST..END)
  printf '%s\n' "${samples[@]:$2:$(($3 - $2))}" |
    awk -v c="$1" '{ print c == "rss" ? $1 : c == "cache" ? $2 : $1 - $2 }' |
    sort -n | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'
}
q2=($((n / 4)) $((n / 2))) q4=($((3 * n / 4)) "$n")
rss_early=$(median_kib rss "${q2[@]}")
early=$(median_kib outside "${q2[@]}")
late=$(median_kib outside "${q4[@]}")
peak=$(printf '%s\n' "${samples[@]}" | awk '$1 > p { p = $1 } END { print p }')
growth=$(awk -v a="$early" -v b="$late" -v r="$rss_early" 'BEGIN { printf "%.1f", (b - a) * 100 / r }')
echo "resident memory: median $((rss_early / 1024)) MiB in the second quarter," \
  "$(($(median_kib rss "${q4[@]}") / 1024)) MiB in the last, peak $((peak / 1024)) MiB;" \
  "the caches $(($(median_kib cache "${q2[@]}") / 1024)) MiB, then $(($(median_kib cache "${q4[@]}") / 1024)) MiB"
echo "outside the caches ($n samples): median $((early / 1024)) MiB in the second quarter," \
  "$((late / 1024)) MiB in the last (${growth}% of the resident memory)"
awk -v g="$growth" 'BEGIN { exit !(g < 8) }' ||
  fail "memory outside the caches grew by ${growth}% of the resident memory from the second quarter to the last"
((peak <= (cache_mb + 64) * 1024)) || fail "resident memory peaked at $((peak / 1024)) MiB, over the cache bound plus 64 MiB"

# The caches stayed within their bound.
while read -r cache bytes; do
  capacity=$(sed -n "s/^blendtile_cache_capacity_bytes{cache=\"$cache\"} //p" "$tmp/metrics.txt")
  echo "cache $cache: $((bytes / 1048576)) MiB of $((capacity / 1048576)) MiB"
  ((bytes <= capacity)) || fail "cache $cache holds $bytes bytes, over its $capacity"
done < <(sed -n 's/^blendtile_cache_bytes{cache="\([a-z]*\)"} \([0-9]*\)$/\1 \2/p' "$tmp/metrics.txt")

stop_pids "$server_pid"
wait "$server_pid" 2>/dev/null || true
server_pid=""
[[ $status == 0 ]] && echo "soak: passed"
exit $status
