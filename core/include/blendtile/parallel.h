// The one parallel-for of blendtile. Work is split into fixed ranges whose bounds depend only on
// the problem size and grain, never on the thread count, and every output is written by exactly
// one range, so results are byte-identical for any number of threads. A caller may take its grain
// from thread_count() only where no output depends on the ranges' bounds (png_bands' row
// streams: a row is the same whichever range renders it). Thread-safe.
//
// Ranges run on the calling thread and on one process-wide pool of helper threads, started once
// and kept. The thread count is a budget shared by everything that computes: at most that many
// threads run ranges at once, however many callers there are, and a ComputeSlot lets a thread that
// works outside parallel_for (a server's generation) count against the same budget.
#pragma once

#include <functional>

namespace blendtile {

// The budget of computing threads: 0 (the default) means one per hardware thread. Affects speed
// only. The pool grows to count − 1 helpers when first needed and never shrinks; a lower count
// later leaves the extra helpers idle.
void set_thread_count(int threads);
int thread_count();

// Calls body(begin, end) for consecutive ranges that cover [0, n), each at most `grain` long,
// and returns when all are done. The caller runs ranges itself, so a call always progresses;
// helpers join while the budget has room. body must not throw. May be nested.
void parallel_for(int n, int grain, const std::function<void(int begin, int end)>& body);

// Threads ever started by the pool (for tests and measurements).
int pool_threads_started();

// While alive, the calling thread counts as one of the budget's computing threads, so helpers
// leave it its share; parallel_for from it does not count it twice. Not movable between threads.
class ComputeSlot {
 public:
  ComputeSlot();
  ~ComputeSlot();
  ComputeSlot(const ComputeSlot&) = delete;
  ComputeSlot& operator=(const ComputeSlot&) = delete;

 private:
  bool counted_;  // false when the thread already held a slot
};

}  // namespace blendtile
