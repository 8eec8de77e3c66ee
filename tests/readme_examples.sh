#!/usr/bin/env bash
# Runs the README's example blocks as written, in a scratch folder where texture.png, a.png and
# b.png exist: every ```sh example block with the built `blendtile` on PATH, and every
# ```sh server-example block against a blendtile-server started here (port 0, its URL in
# $BLENDTILE). Fails on the first error.
#   tests/readme_examples.sh README.md BIN_DIR SERVER_BIN TESTDATA_DIR
set -euo pipefail
source "$(dirname "$0")/server_lib.sh"
readme=$1 bin_dir=$2 server_bin=$3 data=$4
work=$(mktemp -d)
server_pid=""
cleanup() {
  [[ -n "$server_pid" ]] && kill "$server_pid" 2>/dev/null && wait "$server_pid" 2>/dev/null
  rm -rf "$work"
}
trap cleanup EXIT
cp "$data/astronaut.png" "$work/texture.png"
cp "$data/brick.png" "$work/a.png"
cp "$data/coffee.png" "$work/b.png"
awk -v dir="$work" '
  /^```sh example/ { on = 1; n++; file = dir "/cli" n ".sh"; next }
  /^```sh server-example/ { on = 1; n++; file = dir "/server" n ".sh"; next }
  /^```/ { on = 0 }
  on { print > file }' "$readme"
shopt -s nullglob
cli_blocks=("$work"/cli*.sh)
server_blocks=("$work"/server*.sh)
[[ ${#cli_blocks[@]} -gt 0 && ${#server_blocks[@]} -gt 0 ]] || { echo "example blocks missing in $readme"; exit 1; }
cd "$work"
for b in "${cli_blocks[@]}"; do
  echo "== $(basename "$b")"
  PATH="$bin_dir:$PATH" bash -euo pipefail -x "$b"
done

start_server "$work/server.log" "$server_bin" --data-dir "$work/data"
export BLENDTILE=$server_url
for b in "${server_blocks[@]}"; do
  echo "== $(basename "$b") against $BLENDTILE"
  bash -euo pipefail -x "$b"
done
echo "${#cli_blocks[@]} command-line and ${#server_blocks[@]} server example block(s) ran"
