#!/usr/bin/env bash
# /metrics after some traffic passes `promtool check metrics` (Debian's prometheus package), and
# the README's metrics table lists exactly the metric families the server exposes.
#   metrics_test.sh SERVER_BIN README
set -euo pipefail
source "$(dirname "$0")/../server_lib.sh"
server_bin=$1 readme=$2
tmp=$(mktemp -d)
server_pid=""
trap 'stop_pids ${server_pid:+"$server_pid"}; rm -rf "$tmp"' EXIT
start_server "$tmp/server.log" "$server_bin" --data-dir "$tmp/data"

# Traffic that touches every family: creations, a miss then a hit, errors.
tile=$(curl -sSf -H 'Content-Type: application/json' -d '{"source":"perlin","width":64,"height":64}' \
  "$server_url/v1/tiles" | jq -r .id)
curl -sSf -o /dev/null "$server_url/v1/tiles/$tile/map?width=256&height=256"
curl -sSf -o /dev/null "$server_url/v1/tiles/$tile/map?width=256&height=256"
curl -s -o /dev/null "$server_url/v1/tiles/$tile/map?width=-1"
curl -s -o /dev/null "$server_url/no/such/route"
curl -sSf -o "$tmp/metrics.txt" "$server_url/metrics"

promtool check metrics <"$tmp/metrics.txt" || { echo "promtool refused /metrics:"; cat "$tmp/metrics.txt"; exit 1; }
grep -q '^blendtile_cache_hits_total{cache="responses"} [1-9]' "$tmp/metrics.txt" ||
  { echo "the repeated map was not counted as a hit"; exit 1; }
grep -q '^blendtile_http_requests_total{route="/v1/tiles/{id}/map",status="422"} 1$' "$tmp/metrics.txt" ||
  { echo "the refused map request was not counted by route and status"; cat "$tmp/metrics.txt"; exit 1; }

exposed=$(sed -n 's/^# TYPE \([a-z_]*\) .*/\1/p' "$tmp/metrics.txt" | sort)
# The README's table: rows that start with | `blendtile_…`.
listed=$(sed -n 's/^| `\(blendtile_[a-z_]*\)`.*/\1/p' "$readme" | sort)
if [[ "$exposed" != "$listed" ]]; then
  echo "README's metrics table and /metrics differ (< exposed, > listed):"
  diff <(echo "$exposed") <(echo "$listed") || true
  exit 1
fi
echo "metrics test: promtool accepts /metrics; README lists all $(echo "$exposed" | wc -l) families"
