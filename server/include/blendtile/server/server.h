// The blendtile-server process: store, service, HTTP server, access log, metrics, signals.
#pragma once

#include "blendtile/server/config.h"

namespace blendtile::server {

// Runs until SIGTERM or SIGINT, then drains in-flight requests. Returns the exit status: 0 after a
// clean stop, 1 when the server cannot start (the reason is logged).
int run_server(const ServerConfig& config);

}  // namespace blendtile::server
