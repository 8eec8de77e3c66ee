#include "blendtile/server/generation_gate.h"

namespace blendtile::server {

std::optional<GenerationGate::Ticket> GenerationGate::enter() {
  std::unique_lock lock(mutex_);
  if (running_ >= workers_) {
    if (waiting_ >= queue_) return std::nullopt;
    ++waiting_;
    slot_free_.wait(lock, [&] { return running_ < workers_; });
    --waiting_;
  }
  ++running_;
  return Ticket(this);
}

void GenerationGate::leave() {
  {
    std::lock_guard lock(mutex_);
    --running_;
  }
  slot_free_.notify_one();
}

int GenerationGate::running() const {
  std::lock_guard lock(mutex_);
  return running_;
}

int GenerationGate::waiting() const {
  std::lock_guard lock(mutex_);
  return waiting_;
}

}  // namespace blendtile::server
