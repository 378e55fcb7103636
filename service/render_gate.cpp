#include "service/render_gate.h"

namespace boxwood {

std::optional<RenderGate::Slot> RenderGate::enter(Clock::time_point deadline, Admission* why) {
  std::unique_lock lock(mutex_);
  if (c_.active >= max_active_) {
    if (c_.queued >= max_queued_) {
      c_.refused_full++;
      *why = Admission::QueueFull;
      return std::nullopt;
    }
    c_.queued++;
    bool got = freed_.wait_until(lock, deadline, [&] { return c_.active < max_active_; });
    c_.queued--;
    if (!got) {
      c_.timed_out++;
      *why = Admission::TimedOut;
      return std::nullopt;
    }
  }
  c_.active++;
  c_.admitted++;
  *why = Admission::Admitted;
  return std::optional<Slot>(std::in_place, this);
}

void RenderGate::release() {
  {
    std::lock_guard lock(mutex_);
    c_.active--;
  }
  freed_.notify_one();
}

RenderGate::Counters RenderGate::counters() const {
  std::lock_guard lock(mutex_);
  return c_;
}

}  // namespace boxwood
