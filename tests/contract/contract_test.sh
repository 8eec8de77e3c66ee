#!/usr/bin/env bash
# The served OpenAPI document, checked by node tools from package-lock.json, installed into the
# build tree (once per lock file):
#   contract_test.sh install  WORK_DIR
#   contract_test.sh validate WORK_DIR SERVER_BIN ARTIFACTS_DIR   valid, lint-clean, rendered
#   contract_test.sh contract WORK_DIR SERVER_BIN TESTDATA_DIR ARTIFACTS_DIR   server vs document
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../server_lib.sh"
mode=$1
mkdir -p "$2"
work=$(cd "$2" && pwd)

if [[ $mode == install ]]; then
  cp "$here/package.json" "$here/package-lock.json" "$work/"
  if ! cmp -s "$here/package-lock.json" "$work/node_modules/.installed-from-lock.json"; then
    (cd "$work" && npm ci --no-audit --no-fund --loglevel=error)
    cp "$here/package-lock.json" "$work/node_modules/.installed-from-lock.json"
  fi
  exit 0
fi

cmp -s "$here/package-lock.json" "$work/node_modules/.installed-from-lock.json" ||
  { echo "the node tools are not installed from this lock file: run '$0 install $2' first"; exit 1; }
cp "$here"/*.mjs "$work/"
server_bin=$(realpath "$3")
data=$(mktemp -d)
server_pid=""
trap 'stop_pids ${server_pid:+"$server_pid"}; rm -rf "$data"' EXIT
# The bad-request catalogue's body limit (1 MiB), as tests/server/bad_requests_test.cc runs it.
start_server "$data/server.log" "$server_bin" --data-dir "$data/store" --max-body-mb 1
status=0
case $mode in
  validate)
    mkdir -p "$4"
    artifacts=$(cd "$4" && pwd)
    (cd "$work" && node validate.mjs "$server_url" "$here/../../api/openapi.yaml" "$artifacts") ||
      status=$?
    ;;
  contract)
    testdata=$(cd "$4" && pwd)
    mkdir -p "$5"
    artifacts=$(cd "$5" && pwd)
    (cd "$work" && node contract.mjs "$server_url" "$testdata" "$artifacts/contract-requests.txt") ||
      status=$?
    ;;
  *) echo "unknown mode $mode"; exit 2 ;;
esac
if ((status != 0)); then
  echo "--- server log"
  tail -n 40 "$data/server.log"
fi
exit $status
