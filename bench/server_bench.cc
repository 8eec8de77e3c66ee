// What a map request costs over HTTP on loopback: cold (a new tile's recipe posted and its 512²
// PNG map made) against cached (the same map again, from the response cache). The server runs in
// this process on a memory store with the default configuration's caches.
// Run: build/bench/blendtile_server_bench --benchmark_repetitions=5
// --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <httplib.h>

#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "blendtile/api/http_api.h"
#include "blendtile/map_encode.h"
#include "blendtile/server/server.h"
#include "blendtile/server/store.h"
#include "blendtile/server/tile_service.h"

namespace blendtile {
namespace {

struct LoopbackServer {
  server::MemoryStore store;
  server::TileService service{store, server::ServiceOptions{}, nullptr};
  httplib::Server http;
  std::thread thread;
  int port = 0;

  LoopbackServer() {
    server::tune_allocator();  // as blendtile-server runs
    http.set_tcp_nodelay(true);
    http.set_keep_alive_max_count(1000000);
    api::register_routes(http, service, api::ApiOptions{});
    port = http.bind_to_any_port("127.0.0.1");
    thread = std::thread([this] { http.listen_after_bind(); });
  }
  ~LoopbackServer() {
    http.stop();
    thread.join();
  }
};

LoopbackServer& server() {
  static LoopbackServer s;
  return s;
}

std::string new_tile(httplib::Client& c, uint64_t seed) {
  auto r = c.Post("/v1/tiles", R"({"source":"perlin","seed":)" + std::to_string(seed) + "}",
                  "application/json");
  return nlohmann::json::parse(r->body)["id"];
}

constexpr char kMap[] = "/map?width=512&height=512";

void BM_MapRequestCold(benchmark::State& state) {
  httplib::Client c("127.0.0.1", server().port);
  static uint64_t seed = 1000;
  for (auto _ : state) {
    const std::string id = new_tile(c, seed++);
    auto r = c.Get("/v1/tiles/" + id + kMap);
    if (!r || r->status != 200) state.SkipWithError("map request failed");
  }
}
BENCHMARK(BM_MapRequestCold)->Unit(benchmark::kMillisecond)->UseRealTime();

// The first map request of a tile made earlier (the tiles are posted before the timing starts):
// its planes come from the processed cache, its map is rendered and encoded.
void BM_MapRequestNewTile(benchmark::State& state) {
  httplib::Client c("127.0.0.1", server().port);
  static uint64_t seed = 500000;
  std::vector<std::string> ids;
  for (int64_t i = 0; i < state.max_iterations; ++i) ids.push_back(new_tile(c, seed++));
  size_t next = 0;
  for (auto _ : state) {
    auto r = c.Get("/v1/tiles/" + ids[next++] + kMap);
    if (!r || r->status != 200 || r->get_header_value("X-Cache") != "miss") {
      state.SkipWithError("not a first map request");
    }
  }
}
BENCHMARK(BM_MapRequestNewTile)->Iterations(200)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same first map, asked of the service directly (no HTTP): what the request adds around it.
void BM_MapRenderNewTile(benchmark::State& state) {
  httplib::Client c("127.0.0.1", server().port);
  static uint64_t seed = 900000;
  std::vector<std::string> ids;
  for (int64_t i = 0; i < state.max_iterations; ++i) ids.push_back(new_tile(c, seed++));
  const MapOptions map{512, 512, 0, 0, 0};
  size_t next = 0;
  for (auto _ : state) {
    const std::string& id = ids[next++];
    auto r = server().service.render("bench/" + id, id, [&](const api::RenderInputs& in) {
      return encode_map(in.tiles.variants, in.map_samples, map, EncodeOptions{});
    });
    if (!r.ok() || r->cache_hit) state.SkipWithError("not a first render");
  }
}
BENCHMARK(BM_MapRenderNewTile)->Iterations(200)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MapRequestCached(benchmark::State& state) {
  httplib::Client c("127.0.0.1", server().port);
  const std::string path = "/v1/tiles/" + new_tile(c, 1) + kMap;
  c.Get(path);  // warm
  size_t bytes = 0;
  for (auto _ : state) {
    auto r = c.Get(path);
    if (!r || r->status != 200 || r->get_header_value("X-Cache") != "hit") {
      state.SkipWithError("not a cache hit");
    }
    bytes = r->body.size();
  }
  state.counters["png_bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_MapRequestCached)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
}  // namespace blendtile

BENCHMARK_MAIN();
