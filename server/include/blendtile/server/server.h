// The blendtile-server process: store, service, HTTP server, access log, metrics, signals.
#pragma once

#include "blendtile/server/config.h"

namespace blendtile::server {

// Runs until SIGTERM or SIGINT, then drains in-flight requests. Returns the exit status: 0 after a
// clean stop, 1 when the server cannot start (the reason is logged).
int run_server(const ServerConfig& config);

// glibc's allocator as run_server sets it (a fixed 256 KiB mmap threshold, 4 arenas); for
// programs that run the service in process, like bench/server_bench.cc. Call before any threads.
void tune_allocator();

// Starts the process again (same pid, same argv) with glibc's per-thread malloc caches off,
// unless GLIBC_TUNABLES sets their count already; returns only when it did not. First thing in
// main, before any thread: the caches cannot be turned off in a running process.
void exec_with_allocator_tunables(char** argv);

}  // namespace blendtile::server
