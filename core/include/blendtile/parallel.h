// The one parallel-for of blendtile. Work is split into fixed ranges whose bounds depend only on
// the problem size, never on the thread count, and every output is written by exactly one range,
// so results are byte-identical for any number of threads. Thread-safe.
#pragma once

#include <functional>

namespace blendtile {

// Threads used by parallel_for: 0 (the default) means one per hardware thread. Affects speed only.
void set_thread_count(int threads);
int thread_count();

// Calls body(begin, end) for consecutive ranges that cover [0, n), each at most `grain` long,
// from up to thread_count() threads, and returns when all are done. body must not throw.
void parallel_for(int n, int grain, const std::function<void(int begin, int end)>& body);

}  // namespace blendtile
