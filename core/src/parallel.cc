#include "blendtile/parallel.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace blendtile {
namespace {
std::atomic<int> g_threads{0};
}  // namespace

void set_thread_count(int threads) { g_threads.store(std::max(0, threads)); }

int thread_count() {
  int t = g_threads.load();
  if (t > 0) return t;
  return std::max(1u, std::thread::hardware_concurrency());
}

void parallel_for(int n, int grain, const std::function<void(int, int)>& body) {
  if (n <= 0) return;
  grain = std::max(1, grain);
  const int chunks = (n + grain - 1) / grain;
  const int workers = std::min(thread_count(), chunks);
  if (workers <= 1) {
    for (int b = 0; b < n; b += grain) body(b, std::min(n, b + grain));
    return;
  }
  std::atomic<int> next{0};
  auto run = [&] {
    for (int c = next.fetch_add(1); c < chunks; c = next.fetch_add(1)) {
      const int b = c * grain;
      body(b, std::min(n, b + grain));
    }
  };
  std::vector<std::jthread> pool;
  pool.reserve(workers - 1);
  for (int i = 1; i < workers; ++i) pool.emplace_back(run);
  run();
}

}  // namespace blendtile
