#!/usr/bin/env bash
# Runs the README's example blocks as written, in a scratch folder where texture.png, a.png and
# b.png exist: every ```sh example block with the built `blendtile` on PATH, and every
# ```sh server-example block against a blendtile-server started here (port 0, its URL in
# $BLENDTILE). Fails on the first error.
#   tests/readme_examples.sh README.md BIN_DIR SERVER_BIN TESTDATA_DIR
set -euo pipefail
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

"$server_bin" --port 0 --data-dir "$work/data" > "$work/server.log" 2>&1 &
server_pid=$!
for _ in $(seq 100); do
  grep -q '^listening on ' "$work/server.log" && break
  sleep 0.1
done
export BLENDTILE
BLENDTILE=$(sed -n 's/^listening on //p' "$work/server.log" | head -1)
[[ -n "$BLENDTILE" ]] || { cat "$work/server.log"; exit 1; }
for b in "${server_blocks[@]}"; do
  echo "== $(basename "$b") against $BLENDTILE"
  bash -euo pipefail -x "$b"
done
echo "${#cli_blocks[@]} command-line and ${#server_blocks[@]} server example block(s) ran"
