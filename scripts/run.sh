#!/usr/bin/env bash
# The main job: installs what is missing, builds (Release) and runs blendtile.
#   scripts/run.sh                 make a demo tile and map into ./out
#   scripts/run.sh tile --perlin -o tile.png    any blendtile command
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh" "$root/build" >/dev/null
bin="$root/build/cli/blendtile"
if [[ $# -gt 0 ]]; then exec "$bin" "$@"; fi
mkdir -p out
"$bin" tile --perlin --variants 4 --json -o out/tile.png
"$bin" map --perlin --variants 4 --width 2048 --height 2048 -o out/map.png
echo "wrote out/tile.png and out/map.png"
