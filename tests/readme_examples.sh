#!/usr/bin/env bash
# Runs the README's example blocks as written, in a scratch folder where texture.png, a.png and
# b.png exist: every ```sh example block with the built `blendtile` on PATH, and every
# ```sh server-example block against a blendtile-server started here (port 0, its URL in
# $BLENDTILE). The files a `<!-- same-bytes: FILE… -->` comment names must come out of both
# kinds of block byte for byte. Fails on the first error.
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

same_bytes=$(sed -n 's/^<!-- same-bytes: \(.*\) -->$/\1/p' "$readme")
mkdir "$work/cli-made"
for f in $same_bytes; do mv "$f" "$work/cli-made/$f"; done

start_server "$work/server.log" "$server_bin" --data-dir "$work/data"
export BLENDTILE=$server_url
for b in "${server_blocks[@]}"; do
  echo "== $(basename "$b") against $BLENDTILE"
  bash -euo pipefail -x "$b"
done
for f in $same_bytes; do
  cmp "$work/cli-made/$f" "$f" || { echo "$f: the command line and the server differ"; exit 1; }
done
echo "${#cli_blocks[@]} command-line and ${#server_blocks[@]} server example block(s) ran"
