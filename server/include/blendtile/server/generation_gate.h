// Admission control for generations (tile pipelines, encodes): at most `workers` run at once and
// at most `queue` wait; past that a caller is refused at once, so overload answers 503 instead of
// piling up. Cache hits never pass through here. Thread-safe.
#pragma once

#include <condition_variable>
#include <mutex>
#include <optional>

namespace blendtile::server {

class GenerationGate {
 public:
  GenerationGate(int workers, int queue) : workers_(workers), queue_(queue) {}

  // Holds a worker slot while alive.
  class Ticket {
   public:
    explicit Ticket(GenerationGate* gate) : gate_(gate) {}
    Ticket(Ticket&& other) noexcept : gate_(other.gate_) { other.gate_ = nullptr; }
    Ticket& operator=(Ticket&&) = delete;
    ~Ticket() {
      if (gate_) gate_->leave();
    }

   private:
    GenerationGate* gate_;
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
