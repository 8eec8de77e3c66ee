#include "blendtile/parallel.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <list>
#include <mutex>
#include <thread>

namespace blendtile {
namespace {

std::atomic<int> g_threads{0};

// True on a thread already counted against the budget: a helper, a caller inside parallel_for or
// a holder of a ComputeSlot.
thread_local bool t_counted = false;

struct Job {
  const std::function<void(int, int)>* body;
  int n;
  int grain;
  int chunks;
  int max_helpers;
  std::atomic<int> next{0};
  int helpers = 0;  // helpers inside run(); guarded by Pool::mutex_

  void run() {
    for (int c = next.fetch_add(1); c < chunks; c = next.fetch_add(1)) {
      const int b = c * grain;
      (*body)(b, std::min(n, b + grain));
    }
  }
  bool wants_helper() const { return helpers < max_helpers && next.load() < chunks; }
};

class Pool {
 public:
  void run(Job& job) {
    const bool count_caller = !t_counted;
    {
      std::lock_guard lock(mutex_);
      grow_locked(thread_count() - 1);
      jobs_.push_back(&job);
      if (count_caller) ++running_;
    }
    work_.notify_all();
    t_counted = true;
    job.run();
    t_counted = !count_caller;
    {
      std::unique_lock lock(mutex_);
      // Helpers still finishing a range of this job hold a pointer to it.
      done_.wait(lock, [&] { return job.helpers == 0; });
      jobs_.remove(&job);
      if (count_caller) --running_;
    }
    if (count_caller) work_.notify_all();  // room in the budget for helpers of other jobs
  }

  void enter_slot() {
    std::lock_guard lock(mutex_);
    ++running_;
  }
  void leave_slot() {
    {
      std::lock_guard lock(mutex_);
      --running_;
    }
    work_.notify_all();
  }

  int started() {
    std::lock_guard lock(mutex_);
    return started_;
  }

 private:
  void grow_locked(int helpers) {
    for (; started_ < helpers; ++started_) std::thread([this] { help(); }).detach();
  }

  Job* job_wanting_help_locked() {
    if (running_ >= thread_count()) return nullptr;
    for (Job* j : jobs_) {
      if (j->wants_helper()) return j;
    }
    return nullptr;
  }

  void help() {
    t_counted = true;
    std::unique_lock lock(mutex_);
    for (;;) {
      Job* job = nullptr;
      work_.wait(lock, [&] { return (job = job_wanting_help_locked()) != nullptr; });
      ++job->helpers;
      ++running_;
      lock.unlock();
      job->run();
      lock.lock();
      --running_;
      if (--job->helpers == 0) done_.notify_all();
      work_.notify_all();
    }
  }

  std::mutex mutex_;
  std::condition_variable work_;  // a job was posted or the budget has room
  std::condition_variable done_;  // a job lost its last helper
  std::list<Job*> jobs_;          // running jobs, oldest first
  int started_ = 0;               // helpers, all alive for good
  int running_ = 0;               // threads counted against the budget right now
};

// Never destroyed: its helpers wait for work until the process ends, and a caller still in
// parallel_for during exit must not find it gone.
Pool& pool() {
  static Pool* p = new Pool;
  return *p;
}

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
  Job job{&body, n, grain, chunks, workers - 1};
  pool().run(job);
}

int pool_threads_started() { return pool().started(); }

ComputeSlot::ComputeSlot() : counted_(!t_counted) {
  if (!counted_) return;
  pool().enter_slot();
  t_counted = true;
}

ComputeSlot::~ComputeSlot() {
  if (!counted_) return;
  t_counted = false;
  pool().leave_slot();
}

}  // namespace blendtile
