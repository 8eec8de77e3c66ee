#!/usr/bin/env bash
# The main job: installs what is missing, builds (Release) and runs blendtile-server on
# http://127.0.0.1:8080 with its data in ./data. Arguments go to the server, e.g.
#   scripts/run.sh --port 0 --data-dir /var/lib/blendtile --log-format json
# Every flag has a BLENDTILE_* environment variable too (see the README).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/install-deps.sh" --build
"$root/scripts/build.sh" "$root/build" >/dev/null
exec "$root/build/server/blendtile-server" "$@"
