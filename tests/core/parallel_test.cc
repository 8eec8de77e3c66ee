// The pool behind parallel_for: started once, shared by every caller, bounded by one budget.
#include "blendtile/parallel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

namespace blendtile {
namespace {

// Counts bodies running at once and remembers the most.
class Concurrency {
 public:
  void enter() {
    const int n = ++now_;
    int p = peak_.load();
    while (n > p && !peak_.compare_exchange_weak(p, n)) {
    }
  }
  void leave() { --now_; }
  int peak() const { return peak_.load(); }

 private:
  std::atomic<int> now_{0};
  std::atomic<int> peak_{0};
};

void slow_body(Concurrency& c) {
  c.enter();
  std::this_thread::sleep_for(std::chrono::milliseconds(10));
  c.leave();
}

TEST(ParallelPool, ReusesItsThreadsAcrossCalls) {
  set_thread_count(4);
  const int pool_before = pool_threads_started();  // earlier tests may have grown it
  // A thread_local starts false on every thread: counting first sightings counts threads.
  static thread_local bool seen = false;
  std::atomic<int> threads_seen{0};
  for (int call = 0; call < 30; ++call) {
    parallel_for(64, 1, [&](int, int) {
      if (!seen) {
        seen = true;
        ++threads_seen;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    });
  }
  set_thread_count(0);
  // The caller and the pool's helpers, whatever the number of calls (new threads per call made
  // some 90 here).
  const int helpers = std::max(pool_before, 3);
  EXPECT_LE(pool_threads_started(), helpers);
  EXPECT_LE(threads_seen.load(), helpers + 1);
}

TEST(ParallelPool, ConcurrentAndNestedCallsCoverEveryIndexOnce) {
  set_thread_count(3);
  std::vector<std::thread> callers;
  std::vector<std::vector<int>> hits(6, std::vector<int>(40 * 50, 0));
  for (int k = 0; k < 6; ++k) {
    callers.emplace_back([&, k] {
      parallel_for(40, 3, [&](int b, int e) {
        for (int row = b; row < e; ++row) {
          parallel_for(50, 7, [&](int cb, int ce) {
            for (int col = cb; col < ce; ++col) ++hits[k][row * 50 + col];
          });
        }
      });
    });
  }
  for (std::thread& t : callers) t.join();
  set_thread_count(0);
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(std::count(hits[k].begin(), hits[k].end(), 1), 40 * 50) << k;
  }
}

TEST(ParallelPool, HelpersJoinALoneCaller) {
  set_thread_count(3);
  Concurrency c;
  parallel_for(30, 1, [&](int, int) { slow_body(c); });
  set_thread_count(0);
  EXPECT_GT(c.peak(), 1);
  EXPECT_LE(c.peak(), 3);
}

TEST(ParallelPool, SlotsHeldElsewhereLeaveNoRoomForHelpers) {
  set_thread_count(3);
  std::atomic<int> holding{0};
  std::atomic<bool> release{false};
  std::vector<std::thread> holders;
  for (int i = 0; i < 2; ++i) {
    holders.emplace_back([&] {
      ComputeSlot slot;
      ++holding;
      while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    });
  }
  while (holding < 2) std::this_thread::yield();
  Concurrency c;
  parallel_for(20, 1, [&](int, int) { slow_body(c); });  // the caller is the budget's third
  EXPECT_EQ(c.peak(), 1);
  release = true;
  for (std::thread& t : holders) t.join();
  set_thread_count(0);
}

}  // namespace
}  // namespace blendtile
