#include "blendtile/server/generation_gate.h"

namespace blendtile::server {

std::optional<GenerationGate::Ticket> GenerationGate::enter(size_t bytes) {
  std::unique_lock lock(mutex_);
  const auto fits = [&] {
    return running_ < workers_ && (running_ == 0 || (bytes_in_flight_ <= byte_budget_ &&
                                                     bytes <= byte_budget_ - bytes_in_flight_));
  };
  if (!fits()) {
    if (waiting_ >= queue_) return std::nullopt;
    ++waiting_;
    slot_free_.wait(lock, fits);
    --waiting_;
  }
  ++running_;
  bytes_in_flight_ += bytes;
  return Ticket(this, bytes);
}

void GenerationGate::leave(size_t bytes) {
  {
    std::lock_guard lock(mutex_);
    --running_;
    bytes_in_flight_ -= bytes;
  }
  // Every waiter: one that needs fewer bytes may fit where the first does not.
  slot_free_.notify_all();
}

int GenerationGate::running() const {
  std::lock_guard lock(mutex_);
  return running_;
}

int GenerationGate::waiting() const {
  std::lock_guard lock(mutex_);
  return waiting_;
}

size_t GenerationGate::bytes_in_flight() const {
  std::lock_guard lock(mutex_);
  return bytes_in_flight_;
}

}  // namespace blendtile::server
