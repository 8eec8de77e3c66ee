// Admission control for generations (tile pipelines, encodes): at most `workers` run at once and
// at most `queue` wait; past that a caller is refused at once, so overload answers 503 instead of
// piling up. Cache hits never pass through here. A ticket also counts its thread against the
// library's budget of computing threads (blendtile/parallel.h), which the server sets to the same
// number: with every worker busy no pool helper joins in, and a lone generation gets the helpers.
// Each ticket also carries the bytes its generation may hold at its peak (peak_tile_bytes and the
// like, docs/design.md §4.2); a generation waits while those in flight would pass `byte_budget`
// (a lone one always runs), so the memory of generations stays within the budget. Thread-safe.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>

#include "blendtile/parallel.h"

namespace blendtile::server {

class GenerationGate {
 public:
  GenerationGate(int workers, int queue, size_t byte_budget = SIZE_MAX)
      : workers_(workers), queue_(queue), byte_budget_(byte_budget) {}

  // Holds a worker slot while alive; made, moved and ended on the thread that entered.
  class Ticket {
   public:
    Ticket(GenerationGate* gate, size_t bytes)
        : gate_(gate), bytes_(bytes), compute_slot_(std::make_unique<ComputeSlot>()) {}
    Ticket(Ticket&& other) noexcept
        : gate_(other.gate_), bytes_(other.bytes_), compute_slot_(std::move(other.compute_slot_)) {
      other.gate_ = nullptr;
    }
    Ticket& operator=(Ticket&&) = delete;
    ~Ticket() {
      compute_slot_.reset();
      if (gate_) gate_->leave(bytes_);
    }

   private:
    GenerationGate* gate_;
    size_t bytes_;
    std::unique_ptr<ComputeSlot> compute_slot_;
  };

  // A slot for a generation of at most `bytes`, now or after waiting in the queue; nullopt when
  // the queue is full.
  std::optional<Ticket> enter(size_t bytes = 0);

  int running() const;
  int waiting() const;
  size_t bytes_in_flight() const;

 private:
  void leave(size_t bytes);

  const int workers_;
  const int queue_;
  const size_t byte_budget_;
  mutable std::mutex mutex_;
  std::condition_variable slot_free_;
  int running_ = 0;
  int waiting_ = 0;
  size_t bytes_in_flight_ = 0;
};

}  // namespace blendtile::server
