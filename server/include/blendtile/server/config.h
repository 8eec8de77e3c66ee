// The server's configuration: every setting a flag and a BLENDTILE_* environment variable, with the
// defaults documented here and in the README.
#pragma once

#include <cstdint>
#include <string>

namespace blendtile::server {

struct ServerConfig {
  std::string host = "127.0.0.1";        // --host, BLENDTILE_HOST
  int port = 8080;                       // --port, BLENDTILE_PORT; 0 picks a free port
  std::string data_dir = "./data";       // --data-dir, BLENDTILE_DATA_DIR
  int cache_mb = 256;                    // --cache-mb: planes, responses and records together
  int max_body_mb = 32;                  // --max-body-mb: request bodies, also chunked
  int64_t max_source_pixels = 16 << 20;  // --max-source-pixels: uploads, read from the header
  int max_tile_side = 4096;              // --max-tile-side
  int64_t max_map_pixels = 64 << 20;     // --max-map-pixels: maps and blends
  int generation_workers = 0;            // --generation-workers; 0: one per core
  int generation_queue = 64;             // --generation-queue; past it, 503 with Retry-After
  int http_threads = 256;                // --http-threads: connections served at once
  int read_timeout_s = 10;               // --read-timeout
  int write_timeout_s = 10;              // --write-timeout
  int keep_alive_s = 2;                  // --keep-alive-timeout
  int header_timeout_s = 10;             // --header-timeout: a request's headers, whole
  int64_t min_body_rate = 1024;          // --min-body-rate: bytes/s after a header-timeout grace
  std::string log_format = "text";       // --log-format text|json
};

}  // namespace blendtile::server
