// The guard both two-thread codecs (png_rows.h, png_writer.h) put around their worker thread:
// however the caller's scope is left (a row's consumer, a RowSource or a sink may throw), the
// worker is told to stop, through its ring's `abandoned` under the ring's mutex, and joined
// before the ring and the blocks it works on go.
#pragma once

#include <mutex>
#include <thread>

namespace blendtile {

// Ring: anything with `std::mutex mutex`, `std::condition_variable changed`, `bool abandoned`,
// which the worker waits on and checks.
template <class Ring>
class JoinedWorker {
 public:
  JoinedWorker(Ring& ring, std::thread& thread) : ring_(ring), thread_(thread) {}
  ~JoinedWorker() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard lock(ring_.mutex);
      ring_.abandoned = true;
    }
    ring_.changed.notify_all();
    thread_.join();
  }
  JoinedWorker(const JoinedWorker&) = delete;
  JoinedWorker& operator=(const JoinedWorker&) = delete;

 private:
  Ring& ring_;
  std::thread& thread_;
};

}  // namespace blendtile
