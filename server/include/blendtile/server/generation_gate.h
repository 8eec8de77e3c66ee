// Admission control for generations (tile pipelines, encodes): at most `workers` run at once and
// at most `queue` wait; past that a caller is refused at once, so overload answers 503 instead of
// piling up. Cache hits never pass through here. A ticket also counts its thread against the
// library's budget of computing threads (blendtile/parallel.h), which the server sets to the same
// number: with every worker busy no pool helper joins in, and a lone generation gets the helpers.
// Thread-safe.
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>

#include "blendtile/parallel.h"

namespace blendtile::server {

class GenerationGate {
 public:
  GenerationGate(int workers, int queue) : workers_(workers), queue_(queue) {}

  // Holds a worker slot while alive; made, moved and ended on the thread that entered.
  class Ticket {
   public:
    explicit Ticket(GenerationGate* gate)
        : gate_(gate), compute_slot_(std::make_unique<ComputeSlot>()) {}
    Ticket(Ticket&& other) noexcept
        : gate_(other.gate_), compute_slot_(std::move(other.compute_slot_)) {
      other.gate_ = nullptr;
    }
    Ticket& operator=(Ticket&&) = delete;
    ~Ticket() {
      compute_slot_.reset();
      if (gate_) gate_->leave();
    }

   private:
    GenerationGate* gate_;
    std::unique_ptr<ComputeSlot> compute_slot_;
  };

  // A slot now, or after waiting in the queue; nullopt when the queue is full.
  std::optional<Ticket> enter();

  int running() const;
  int waiting() const;

 private:
  void leave();

  const int workers_;
  const int queue_;
  mutable std::mutex mutex_;
  std::condition_variable slot_free_;
  int running_ = 0;
  int waiting_ = 0;
};

}  // namespace blendtile::server
