#!/usr/bin/env bash
# Runs playground.mjs against a fresh server, with playwright-core installed from
# package-lock.json into the build tree (once) and Debian's chromium.
#   playground_test.sh WORK_DIR SERVER_BIN TESTDATA_DIR SCREENSHOT
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../server_lib.sh"
mkdir -p "$1" "$(dirname "$4")"
work=$(cd "$1" && pwd) server_bin=$(realpath "$2") testdata=$(cd "$3" && pwd)
screenshot="$(cd "$(dirname "$4")" && pwd)/$(basename "$4")"
cp "$here/package.json" "$here/package-lock.json" "$here/playground.mjs" "$work/"
# npm ci again only when the lock file changed.
if ! cmp -s "$here/package-lock.json" "$work/node_modules/.installed-from-lock.json"; then
  (cd "$work" && npm ci --no-audit --no-fund --loglevel=error)
  cp "$here/package-lock.json" "$work/node_modules/.installed-from-lock.json"
fi

data=$(mktemp -d)
server_pid=""
trap 'stop_pids ${server_pid:+"$server_pid"}; rm -rf "$data"' EXIT
start_server "$data/server.log" "$server_bin" --data-dir "$data/store"
if ! (cd "$work" && node playground.mjs "$server_url" "$screenshot" "$testdata/coffee.png"); then
  echo "--- server log"
  tail -n 40 "$data/server.log"
  exit 1
fi
