# Shell helpers for the tests that start blendtile-server. Source it; needs bash.

# start_server LOG SERVER_BIN ARGS…
# Starts the server on a free port (--port 0) in the background, with its output in LOG, and
# waits for its first line. Sets server_url (http://127.0.0.1:PORT) and server_pid; fails with the
# log shown if the server does not come up within 10 s.
start_server() {
  local log=$1
  shift
  : >"$log"  # before the first read below, which may come before the background job opens it
  "$@" --port 0 >"$log" 2>&1 &
  server_pid=$!
  server_url=""
  for _ in $(seq 100); do
    server_url=$(sed -n 's/^listening on //p' "$log" | head -1)
    [[ -n "$server_url" ]] && return 0
    kill -0 "$server_pid" 2>/dev/null || break
    sleep 0.1
  done
  echo "blendtile-server did not start:"
  cat "$log"
  return 1
}

# stop_pids PID… : SIGTERM, then wait, ignoring processes already gone.
stop_pids() {
  local pid
  for pid in "$@"; do kill "$pid" 2>/dev/null || true; done
  for pid in "$@"; do wait "$pid" 2>/dev/null || true; done
}
