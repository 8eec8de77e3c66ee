// Crash consistency: clients upload textures and create tiles while the server is killed with
// SIGKILL at random moments and restarted on the same data directory. Whatever was acknowledged
// must come back byte for byte; nothing half-written may be visible.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "blendtile/api/recipe_codec.h"
#include "server_process.h"
#include "test_util.h"

namespace blendtile {
namespace {

using nlohmann::json;

// What the server acknowledged (200 or 201), shared by the client threads.
struct Acknowledged {
  std::mutex mutex;
  std::map<std::string, std::string> textures;  // id → uploaded bytes
  std::map<std::string, std::string> tiles;     // id → the creation response's body
  std::map<std::string, std::string> images;    // id → the first image bytes served
};

// One client until `stop`: uploads new textures, creates Perlin and texture tiles.
void client_loop(int port, uint32_t seed, const std::atomic<bool>& stop, Acknowledged& acked) {
  std::mt19937 rng(seed);
  httplib::Client c("127.0.0.1", port);
  c.set_connection_timeout(1);
  c.set_read_timeout(5);
  for (int op = 0; !stop; ++op) {
    // Paced, so the checks after each round (every resource so far) stay quick.
    std::this_thread::sleep_for(std::chrono::milliseconds(rng() % 20));
    if (rng() % 2 == 0) {
      const Bytes png = *encode_plane(test::random_plane(32, 32, rng()), EncodeOptions{});
      const std::string body(png.begin(), png.end());
      auto r = c.Post("/v1/textures", body, "image/png");
      if (!r || (r->status != 201 && r->status != 200)) continue;  // not acknowledged
      std::lock_guard lock(acked.mutex);
      acked.textures[json::parse(r->body)["id"]] = body;
    } else {
      std::string recipe =
          R"({"source":"perlin","width":32,"height":32,"seed":)" + std::to_string(rng()) + "}";
      {
        std::lock_guard lock(acked.mutex);
        if (!acked.textures.empty() && rng() % 2 == 0) {
          auto it = acked.textures.begin();
          std::advance(it, rng() % acked.textures.size());
          recipe = R"({"source":"texture","width":16,"height":16,"texture":")" + it->first + "\"}";
        }
      }
      auto r = c.Post("/v1/tiles", recipe, "application/json");
      if (!r || (r->status != 201 && r->status != 200)) continue;
      std::lock_guard lock(acked.mutex);
      acked.tiles[json::parse(r->body)["id"]] = r->body;
    }
  }
}

TEST(CrashConsistency, AcknowledgedResourcesSurviveSigkillAtRandomMoments) {
  test::TempDir data;
  test::ServerProcess server({"--data-dir", data.path()});
  Acknowledged acked;
  std::mt19937 schedule(2026);  // the kill moments: random, and the same on every run
  constexpr int kRounds = 20;
  for (int round = 0; round < kRounds; ++round) {
    std::atomic<bool> stop{false};
    std::vector<std::thread> clients;
    for (int i = 0; i < 4; ++i) {
      clients.emplace_back(client_loop, server.port(), round * 16 + i, std::cref(stop),
                           std::ref(acked));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50 + schedule() % 250));
    server.restart(SIGKILL);  // mid-request for some of the four clients
    stop = true;
    for (std::thread& t : clients) t.join();

    // No temporary file is left under any name, and every file is whole.
    for (const auto& e : std::filesystem::recursive_directory_iterator(data.path())) {
      if (!e.is_regular_file()) continue;
      const std::string name = e.path().filename().string();
      ASSERT_FALSE(name.ends_with(".tmp")) << "round " << round << ": " << e.path();
      if (name.ends_with(".json")) {
        const Bytes text = *read_file(e.path().string());
        EXPECT_TRUE(json::accept(text.begin(), text.end())) << "round " << round << ": " << name;
      } else {
        EXPECT_TRUE(api::is_hex_id(name, 64)) << name;
      }
    }
    // Everything acknowledged so far is served, the same bytes every time.
    httplib::Client c = server.client();
    std::lock_guard lock(acked.mutex);
    for (const auto& [id, bytes] : acked.textures) {
      auto r = c.Get("/v1/textures/" + id);
      ASSERT_TRUE(r && r->status == 200) << "round " << round << ": texture " << id << " lost";
      ASSERT_EQ(r->body, bytes) << "round " << round << ": texture " << id;
    }
    for (const auto& [id, body] : acked.tiles) {
      auto meta = c.Get("/v1/tiles/" + id);
      ASSERT_TRUE(meta && meta->status == 200) << "round " << round << ": tile " << id << " lost";
      EXPECT_EQ(json::parse(meta->body)["recipe"], json::parse(body)["recipe"]) << id;
      auto image = c.Get("/v1/tiles/" + id + "/image");
      ASSERT_TRUE(image && image->status == 200) << id;
      auto [first, inserted] = acked.images.emplace(id, image->body);
      ASSERT_EQ(image->body, first->second) << "round " << round << ": tile " << id;
    }
  }
  std::printf("  %d rounds of SIGKILL: %zu textures and %zu tiles acknowledged, all intact\n",
              kRounds, acked.textures.size(), acked.tiles.size());
  EXPECT_GT(acked.textures.size(), 20u);
  EXPECT_GT(acked.tiles.size(), 20u);
}

}  // namespace
}  // namespace blendtile
