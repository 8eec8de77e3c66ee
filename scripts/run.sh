#!/usr/bin/env bash
# The main job: installs what is missing, builds (Release) and runs blendtile-server on
# http://127.0.0.1:8080 with its data in ./data. Arguments go to the server, e.g.
#   scripts/run.sh --port 0 --data-dir /var/lib/blendtile --log-format json
# Every flag has a BLENDTILE_* environment variable too (see the README).
# The server (with the CLI and the codec module), in a tree of its own (build-run: no tests, no benchmarks), so a new machine
# needs only what building needs; a second run configures nothing and starts in seconds.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/install-deps.sh" --build
"$root/scripts/build.sh" "$root/build-run" -DBLENDTILE_BUILD_TESTS=OFF -DBLENDTILE_BUILD_BENCH=OFF \
  >&2
exec "$root/build-run/server/blendtile-server" "$@"
