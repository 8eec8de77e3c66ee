#include <CLI/CLI.hpp>

#include "blendtile/server/config.h"
#include "blendtile/server/server.h"

int main(int argc, char** argv) {
  blendtile::server::exec_with_allocator_tunables(argv);
  blendtile::server::ServerConfig c;
  CLI::App app{"blendtile-server: repeatable blend tiles over HTTP"};
  app.add_option("--host", c.host, "Address to listen on")
      ->envname("BLENDTILE_HOST")
      ->capture_default_str();
  app.add_option("--port", c.port, "Port; 0 picks a free one")
      ->envname("BLENDTILE_PORT")
      ->capture_default_str();
  app.add_option("--data-dir", c.data_dir, "Where textures and recipes are kept")
      ->envname("BLENDTILE_DATA_DIR")
      ->capture_default_str();
  app.add_option("--cache-mb", c.cache_mb,
                 "Cache bound: 15/32 planes, 15/32 responses, 1/16 records")
      ->envname("BLENDTILE_CACHE_MB")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
  app.add_option("--max-body-mb", c.max_body_mb, "Largest request body")
      ->envname("BLENDTILE_MAX_BODY_MB")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  app.add_option("--max-source-pixels", c.max_source_pixels, "Largest upload, width x height")
      ->envname("BLENDTILE_MAX_SOURCE_PIXELS")
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 32))
      ->capture_default_str();
  app.add_option("--max-tile-side", c.max_tile_side, "Largest tile width or height")
      ->envname("BLENDTILE_MAX_TILE_SIDE")
      ->check(CLI::Range(2, 65536))
      ->capture_default_str();
  app.add_option("--max-map-pixels", c.max_map_pixels, "Largest map or blend, width x height")
      ->envname("BLENDTILE_MAX_MAP_PIXELS")
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 34))
      ->capture_default_str();
  app.add_option("--generation-workers", c.generation_workers,
                 "Generations at once, and the computing threads they share; 0 is one per core")
      ->envname("BLENDTILE_GENERATION_WORKERS")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  app.add_option("--generation-queue", c.generation_queue, "Generations that may wait; then 503")
      ->envname("BLENDTILE_GENERATION_QUEUE")
      ->check(CLI::Range(0, 1 << 20))
      ->capture_default_str();
  app.add_option("--http-threads", c.http_threads, "Connections served at once")
      ->envname("BLENDTILE_HTTP_THREADS")
      ->check(CLI::Range(4, 4096))
      ->capture_default_str();
  app.add_option("--read-timeout", c.read_timeout_s, "Seconds to wait for a request's bytes")
      ->envname("BLENDTILE_READ_TIMEOUT")
      ->check(CLI::Range(1, 3600))
      ->capture_default_str();
  app.add_option("--write-timeout", c.write_timeout_s, "Seconds to wait for a client to take bytes")
      ->envname("BLENDTILE_WRITE_TIMEOUT")
      ->check(CLI::Range(1, 3600))
      ->capture_default_str();
  app.add_option("--keep-alive-timeout", c.keep_alive_s, "Seconds an idle connection is kept")
      ->envname("BLENDTILE_KEEP_ALIVE_TIMEOUT")
      ->check(CLI::Range(1, 3600))
      ->capture_default_str();
  app.add_option("--header-timeout", c.header_timeout_s,
                 "Seconds for a request's headers, from its first byte (a new connection's: from "
                 "the accept); then 408")
      ->envname("BLENDTILE_HEADER_TIMEOUT")
      ->check(CLI::Range(1, 3600))
      ->capture_default_str();
  app.add_option("--min-body-rate", c.min_body_rate,
                 "Bytes/s a request body must average after a grace of --header-timeout; then "
                 "408. 0: no floor")
      ->envname("BLENDTILE_MIN_BODY_RATE")
      ->check(CLI::Range(int64_t{0}, int64_t{1} << 30))
      ->capture_default_str();
  app.add_option("--log-format", c.log_format, "text or json")
      ->envname("BLENDTILE_LOG_FORMAT")
      ->check(CLI::IsMember({"text", "json"}))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  return blendtile::server::run_server(c);
}
