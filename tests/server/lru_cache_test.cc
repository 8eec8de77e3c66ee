#include "blendtile/server/lru_cache.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace blendtile::server {
namespace {

using Cache = LruCache<std::string>;

Cache make(size_t capacity) {
  return Cache(capacity, [](const std::string& s) { return s.size(); });
}

std::shared_ptr<const std::string> value(size_t n, char c = 'x') {
  return std::make_shared<const std::string>(n, c);
}

TEST(LruCache, EvictsLeastRecentlyUsedToStayWithinBytes) {
  Cache c = make(100);  // an entry costs its value plus its key
  c.put("a", value(30));
  c.put("b", value(30));
  c.put("c", value(30));
  ASSERT_NE(c.get("a"), nullptr);  // a is now the most recent
  c.put("d", value(30));           // 4 × 31 > 100: the least recent (b) goes
  EXPECT_EQ(c.get("b"), nullptr);
  EXPECT_NE(c.get("a"), nullptr);
  EXPECT_NE(c.get("c"), nullptr);
  EXPECT_NE(c.get("d"), nullptr);
  const CacheStats s = c.stats();
  EXPECT_EQ(s.evictions, 1u);
  EXPECT_EQ(s.entries, 3u);
  EXPECT_EQ(s.bytes, 93u);
  EXPECT_LE(s.bytes, s.capacity);
}

TEST(LruCache, NeverKeepsAValueLargerThanTheBound) {
  Cache c = make(50);
  c.put("big", value(60));
  EXPECT_EQ(c.get("big"), nullptr);
  EXPECT_EQ(c.stats().bytes, 0u);
}

TEST(LruCache, ReplacingAKeyKeepsTheByteCountRight) {
  Cache c = make(100);
  c.put("a", value(10));
  c.put("a", value(40));
  EXPECT_EQ(c.stats().bytes, 41u);
  EXPECT_EQ(*c.get("a"), std::string(40, 'x'));
}

TEST(LruCache, TakeHandsOutTheValueAndForgetsIt) {
  Cache c = make(100);
  c.put("a", value(30));
  c.put("b", value(20, 'y'));
  const std::shared_ptr<const std::string> held = c.get("a");
  const CacheStats before = c.stats();
  std::shared_ptr<const std::string> taken = c.take("a");
  EXPECT_EQ(taken.get(), held.get());  // the value itself, not a copy
  EXPECT_EQ(c.take("a"), nullptr);
  EXPECT_EQ(c.get("a"), nullptr);
  EXPECT_EQ(c.take("absent"), nullptr);
  const CacheStats after = c.stats();
  EXPECT_EQ(after.entries, 1u);
  EXPECT_EQ(after.bytes, 21u);  // b and its key alone
  EXPECT_EQ(after.hits, before.hits);
  EXPECT_EQ(after.evictions, 0u);
  // Its bytes are free again: three more of a's size fit beside b without an eviction.
  for (const char* k : {"c", "d", "e"}) c.put(k, value(25));
  EXPECT_EQ(c.stats().evictions, 0u);
  EXPECT_NE(c.get("b"), nullptr);
}

TEST(LruCache, HitsShareTheValueWithoutCopying) {
  Cache c = make(100);
  auto v = value(10);
  c.put("a", v);
  EXPECT_EQ(c.get("a").get(), v.get());
  EXPECT_EQ(c.stats().hits, 1u);
}

TEST(LruCache, ConcurrentMissesComputeOnce) {
  Cache c = make(1000);
  std::atomic<int> computed{0};
  std::atomic<int> hits{0};
  std::vector<std::thread> threads;
  for (int i = 0; i < 16; ++i) {
    threads.emplace_back([&] {
      bool hit = false;
      Result<Cache::Value> r = c.get_or_compute(
          "k",
          [&]() -> Result<Cache::Value> {
            ++computed;
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
            return value(5, 'y');
          },
          &hit);
      ASSERT_TRUE(r.ok());
      EXPECT_EQ(**r, "yyyyy");
      if (hit) ++hits;
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(computed.load(), 1);
  EXPECT_EQ(hits.load(), 15);
}

TEST(LruCache, ErrorsReachEveryWaiterAndAreNotCached) {
  Cache c = make(1000);
  int calls = 0;
  auto fail = [&]() -> Result<Cache::Value> {
    ++calls;
    return Status::Unavailable("busy");
  };
  EXPECT_EQ(c.get_or_compute("k", fail).status().code(), StatusCode::kUnavailable);
  EXPECT_EQ(c.get_or_compute("k", fail).status().code(), StatusCode::kUnavailable);
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(c.stats().entries, 0u);
}

TEST(LruCache, AThrowingComputationFailsItsWaitersAndIsNotRemembered) {
  Cache c = make(1000);
  // A second caller of the same key must join the computation before it throws; on a loaded
  // machine it may come too late and compute on its own, so the scene is played again.
  for (int attempt = 0; attempt < 20; ++attempt) {
    const std::string key = "k" + std::to_string(attempt);
    std::atomic<bool> waiter_arrived{false}, waiter_computed{false};
    Result<Cache::Value> waited = Status::Internal("not set");
    std::thread waiter;
    auto throwing = [&]() -> Result<Cache::Value> {
      waiter = std::thread([&] {
        waiter_arrived = true;
        waited = c.get_or_compute(key, [&] {
          waiter_computed = true;
          return Result<Cache::Value>(value(1));
        });
      });
      while (!waiter_arrived) std::this_thread::yield();
      std::this_thread::sleep_for(std::chrono::milliseconds(50 << std::min(attempt, 4)));
      throw std::runtime_error("out of luck");
    };
    Result<Cache::Value> first = Status::Internal("not set");
    EXPECT_NO_THROW(first = c.get_or_compute(key, throwing));
    waiter.join();
    EXPECT_EQ(first.status().code(), StatusCode::kInternal);
    EXPECT_NE(first.status().message().find("out of luck"), std::string::npos);
    if (waiter_computed) continue;
    EXPECT_EQ(waited.status().code(), StatusCode::kInternal);
    EXPECT_NE(waited.status().message().find("out of luck"), std::string::npos);
    // The key is free again: the next caller computes and gets its value.
    Result<Cache::Value> later = Status::Internal("not set");
    EXPECT_NO_THROW(later =
                        c.get_or_compute(key, [] { return Result<Cache::Value>(value(3, 'z')); }));
    ASSERT_TRUE(later.ok());
    EXPECT_EQ(**later, "zzz");
    return;
  }
  FAIL() << "the second caller never joined the computation";
}

}  // namespace
}  // namespace blendtile::server
