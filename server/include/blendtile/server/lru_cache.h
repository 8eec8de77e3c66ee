// A least-recently-used cache bounded in bytes, with single flight: concurrent misses of one key
// compute once and all get that result. Values are shared pointers, so a hit hands out a reference,
// never a copy. Thread-safe.
#pragma once

#include <cstddef>
#include <exception>
#include <functional>
#include <future>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include "blendtile/status.h"

namespace blendtile::server {

struct CacheStats {
  uint64_t hits = 0;
  uint64_t misses = 0;
  uint64_t evictions = 0;
  size_t bytes = 0;
  size_t entries = 0;
  size_t capacity = 0;
};

template <class T>
class LruCache {
 public:
  using Value = std::shared_ptr<const T>;

  // `size_of` gives the bytes a value occupies; a value larger than the capacity is never kept.
  LruCache(size_t capacity_bytes, std::function<size_t(const T&)> size_of)
      : capacity_(capacity_bytes), size_of_(std::move(size_of)) {}

  // The value under `key`, or null. Counts a hit or a miss.
  Value get(const std::string& key) {
    std::lock_guard lock(mutex_);
    return find_locked(key);
  }

  // The value under `key` counted as a hit, or null counted as nothing: for a lookup that falls
  // back to get_or_compute, which counts the miss.
  Value get_if_present(const std::string& key) {
    std::lock_guard lock(mutex_);
    if (!index_.contains(key)) return nullptr;
    return find_locked(key);
  }

  // The value under `key`, no longer kept, or null; counted as nothing (a caller has looked it
  // up with get first). A caller left its only owner may take the value apart, not copy it.
  Value take(const std::string& key) {
    std::lock_guard lock(mutex_);
    auto it = index_.find(key);
    if (it == index_.end()) return nullptr;
    Value v = std::move(it->second->value);
    bytes_ -= it->second->bytes;
    order_.erase(it->second);
    index_.erase(it);
    return v;
  }

  // Keeps `value` under `key` (replacing any), evicting the least recently used past capacity.
  void put(const std::string& key, Value value) {
    std::lock_guard lock(mutex_);
    put_locked(key, std::move(value));
  }

  // The cached value, or compute() once however many threads miss the same key at the same time.
  // Errors are returned to every waiter and not cached; an exception from compute() becomes a
  // kInternal error the same way. `hit` tells whether no computation ran for this caller.
  Result<Value> get_or_compute(const std::string& key,
                               const std::function<Result<Value>()>& compute, bool* hit = nullptr) {
    std::shared_future<Result<Value>> pending;
    std::promise<Result<Value>> promise;
    {
      std::lock_guard lock(mutex_);
      if (Value v = find_locked(key)) {
        if (hit) *hit = true;
        return v;
      }
      auto it = in_flight_.find(key);
      if (it != in_flight_.end()) {
        pending = it->second;
      } else {
        in_flight_.emplace(key, promise.get_future().share());
      }
    }
    if (pending.valid()) {
      if (hit) *hit = true;  // another request computed it
      return pending.get();
    }
    if (hit) *hit = false;
    // A throwing compute() must still leave in_flight_ and answer the waiters, or every later
    // request for the key would wait on a promise that was never kept.
    Result<Value> result = Status::Internal("the computation failed");
    try {
      result = compute();
    } catch (const std::exception& e) {
      result = Status::Internal(std::string("the computation failed: ") + e.what());
    } catch (...) {
    }
    {
      std::lock_guard lock(mutex_);
      if (result.ok() && *result) put_locked(key, *result);
      in_flight_.erase(key);
    }
    promise.set_value(result);
    return result;
  }

  CacheStats stats() const {
    std::lock_guard lock(mutex_);
    CacheStats s = stats_;
    s.bytes = bytes_;
    s.entries = index_.size();
    s.capacity = capacity_;
    return s;
  }

 private:
  struct Entry {
    std::string key;
    Value value;
    size_t bytes;
  };

  Value find_locked(const std::string& key) {
    auto it = index_.find(key);
    if (it == index_.end()) {
      ++stats_.misses;
      return nullptr;
    }
    ++stats_.hits;
    order_.splice(order_.begin(), order_, it->second);
    return it->second->value;
  }

  void put_locked(const std::string& key, Value value) {
    const size_t bytes = size_of_(*value) + key.size();
    if (auto it = index_.find(key); it != index_.end()) {
      bytes_ -= it->second->bytes;
      order_.erase(it->second);
      index_.erase(it);
    }
    if (bytes > capacity_) return;
    order_.push_front(Entry{key, std::move(value), bytes});
    index_[key] = order_.begin();
    bytes_ += bytes;
    while (bytes_ > capacity_) {
      Entry& last = order_.back();
      bytes_ -= last.bytes;
      index_.erase(last.key);
      order_.pop_back();
      ++stats_.evictions;
    }
  }

  const size_t capacity_;
  const std::function<size_t(const T&)> size_of_;
  mutable std::mutex mutex_;
  std::list<Entry> order_;  // most recently used first
  std::unordered_map<std::string, typename std::list<Entry>::iterator> index_;
  std::unordered_map<std::string, std::shared_future<Result<Value>>> in_flight_;
  size_t bytes_ = 0;
  CacheStats stats_;
};

}  // namespace blendtile::server
