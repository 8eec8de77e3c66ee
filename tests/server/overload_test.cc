// Overload: many more cold generations than workers plus queue. The excess is refused at once
// with 503 and Retry-After, cache hits stay fast meanwhile, memory stays bounded.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "server_process.h"
#include "test_util.h"

namespace blendtile {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

TEST(Overload, ExcessIsRefusedAtOnceAndHitsStayFast) {
  test::TempDir data;
  test::ServerProcess server({"--data-dir", data.path(), "--generation-workers", "1",
                              "--generation-queue", "2", "--cache-mb", "64"});
  httplib::Client c = server.client();
  const std::string tile =
      test::post_tile(c, R"({"source":"perlin","width":128,"height":128,"variants":4})");
  ASSERT_FALSE(tile.empty());
  const std::string cached = tile + "/map?width=512&height=512";
  ASSERT_EQ(c.Get(cached)->status, 200);
  ASSERT_EQ(c.Get(cached)->get_header_value("X-Cache"), "hit");
  const int64_t rss_before = test::peak_resident_bytes(server.pid());

  std::mutex mutex;
  std::vector<double> hit_latency, refusal_latency;
  int generated = 0, refused = 0, other = 0;
  std::atomic<int> next_seed{1};
  const auto start = Clock::now();
  auto cold_client = [&] {
    httplib::Client cold = server.client();
    while (seconds_since(start) < 3.0) {
      const auto t = Clock::now();
      auto r = cold.Get(
          tile + "/map?width=2048&height=2048&compression=1&seed=" + std::to_string(next_seed++));
      const double latency = seconds_since(t);
      std::lock_guard lock(mutex);
      if (r && r->status == 200) {
        ++generated;
      } else if (r && r->status == 503 && r->get_header_value("Retry-After") == "1") {
        ++refused;
        refusal_latency.push_back(latency);
      } else {
        ++other;
      }
    }
  };
  auto hit_client = [&] {
    httplib::Client hits = server.client();
    while (seconds_since(start) < 3.0) {
      const auto t = Clock::now();
      auto r = hits.Get(cached);
      const double latency = seconds_since(t);
      std::lock_guard lock(mutex);
      if (r && r->status == 200) {
        hit_latency.push_back(latency);
      } else {
        ++other;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  };
  std::vector<std::thread> clients;
  for (int i = 0; i < 12; ++i) clients.emplace_back(cold_client);
  clients.emplace_back(hit_client);
  for (std::thread& t : clients) t.join();

  const double hit_p95 = percentile(hit_latency, 0.95);
  const double refusal_p95 = percentile(refusal_latency, 0.95);
  const double growth_mb =
      static_cast<double>(test::peak_resident_bytes(server.pid()) - rss_before) / 1048576.0;
  std::printf(
      "  12 cold clients on 1 worker + 2 queued for 3 s: %d generated, %d refused (p95 %.1f"
      " ms), %zu hits (p95 %.1f ms), peak RSS +%.0f MiB\n",
      generated, refused, refusal_p95 * 1000, hit_latency.size(), hit_p95 * 1000, growth_mb);
  EXPECT_EQ(other, 0) << "only 200 and 503 with Retry-After are expected";
  EXPECT_GT(generated, 0);
  EXPECT_GT(refused, generated) << "the excess was queued, not refused";
  EXPECT_LT(refusal_p95, 0.25) << "a refusal waited";
  EXPECT_GT(hit_latency.size(), 50u);
  EXPECT_LT(hit_p95, 0.25) << "cache hits slowed down under overload";
  // The caches' 64 MiB plus the one worker's map and encoder buffers.
  if (!test::kSanitized) EXPECT_LT(growth_mb, 64 + 96);
  EXPECT_EQ(c.Get("/healthz")->status, 200);
}

}  // namespace
}  // namespace blendtile
