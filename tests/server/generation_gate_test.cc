#include "blendtile/server/generation_gate.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "blendtile/parallel.h"

namespace blendtile::server {
namespace {

TEST(GenerationGate, RefusesAtOnceWhenWorkersAndQueueAreFull) {
  GenerationGate gate(1, 1);
  auto first = gate.enter();
  ASSERT_TRUE(first.has_value());
  std::atomic<bool> second_in{false};
  std::thread waiter([&] {
    auto second = gate.enter();  // waits in the queue for the first to finish
    second_in = second.has_value();
  });
  while (gate.waiting() == 0) std::this_thread::yield();
  EXPECT_FALSE(gate.enter().has_value());  // the queue is full: refused, not queued
  EXPECT_FALSE(second_in.load());
  first.reset();
  waiter.join();
  EXPECT_TRUE(second_in.load());
  EXPECT_EQ(gate.running(), 0);
}

// Bytes: a generation waits while those running would pass the budget, a lone one always runs,
// and the bytes in flight are those of the tickets alive.
TEST(GenerationGate, KeepsTheBytesInFlightWithinItsBudget) {
  GenerationGate gate(4, 4, 100);
  auto a = gate.enter(60);
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(gate.bytes_in_flight(), 60u);
  auto b = gate.enter(40);  // 100: fits exactly
  ASSERT_TRUE(b.has_value());
  std::atomic<bool> c_in{false};
  std::thread waiter([&] {
    auto c = gate.enter(30);  // 130 would pass the budget: waits though workers are free
    c_in = c.has_value();
  });
  while (gate.waiting() == 0) std::this_thread::yield();
  EXPECT_FALSE(c_in.load());
  EXPECT_EQ(gate.running(), 2);
  b.reset();  // 60 + 30 fits
  waiter.join();
  EXPECT_TRUE(c_in.load());
  a.reset();
  EXPECT_EQ(gate.bytes_in_flight(), 0u);
  auto lone = gate.enter(500);  // over the budget, but alone: runs
  EXPECT_TRUE(lone.has_value());
  EXPECT_EQ(gate.bytes_in_flight(), 500u);
}

// Generations that hold their slot until the test lets them go: exactly `workers` get in (a gate
// that ran fewer at a time would never get there), the rest wait, and none gets in beyond.
TEST(GenerationGate, RunsAsManyAsItsWorkersAndNeverMore) {
  constexpr int kWorkers = 3, kCallers = 12;
  GenerationGate gate(kWorkers, 100);
  std::atomic<int> now{0}, peak{0};
  std::mutex mutex;
  std::condition_variable released_cv;
  bool released = false;
  std::vector<std::thread> threads;
  for (int i = 0; i < kCallers; ++i) {
    threads.emplace_back([&] {
      auto t = gate.enter();
      ASSERT_TRUE(t.has_value());
      const int n = ++now;
      int p = peak.load();
      while (n > p && !peak.compare_exchange_weak(p, n)) {
      }
      std::unique_lock<std::mutex> lock(mutex);
      released_cv.wait(lock, [&] { return released; });
      --now;
    });
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while ((now.load() < kWorkers || gate.waiting() < kCallers - kWorkers) &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(now.load(), kWorkers) << "not as many generations at once as there are workers";
  EXPECT_EQ(gate.running(), kWorkers);
  EXPECT_EQ(gate.waiting(), kCallers - kWorkers);
  // Time for a gate that let in a fourth to show it.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(now.load(), kWorkers);
  {
    std::lock_guard<std::mutex> lock(mutex);
    released = true;
  }
  released_cv.notify_all();
  for (auto& t : threads) t.join();
  EXPECT_EQ(peak.load(), kWorkers);
  EXPECT_EQ(gate.running(), 0);
  EXPECT_EQ(gate.waiting(), 0);
}

// The gate's workers and the library's computing threads are one budget: with every worker busy,
// a generation's parallel_for runs on its own thread alone.
TEST(GenerationGate, BusyWorkersLeaveNoPoolHelpersToAnother) {
  set_thread_count(2);
  GenerationGate gate(2, 0);
  std::atomic<bool> entered{false}, release{false};
  std::thread other([&] {
    auto t = gate.enter();
    entered = t.has_value();
    while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  while (!entered) std::this_thread::yield();
  std::atomic<int> now{0}, peak{0};
  {
    auto mine = gate.enter();
    ASSERT_TRUE(mine.has_value());
    parallel_for(16, 1, [&](int, int) {
      const int n = ++now;
      int p = peak.load();
      while (n > p && !peak.compare_exchange_weak(p, n)) {
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      --now;
    });
  }
  release = true;
  other.join();
  set_thread_count(0);
  EXPECT_EQ(peak.load(), 1);
}

}  // namespace
}  // namespace blendtile::server
