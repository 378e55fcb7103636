// Admission for renders: at most `max_active` run at once, at most `max_queued`
// wait for a slot; a request beyond that is refused at once (the caller answers
// 503 with Retry-After), and a waiting one gives up at its deadline.
#pragma once
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>

namespace boxwood {

using Clock = std::chrono::steady_clock;

class RenderGate {
 public:
  RenderGate(int max_active, int max_queued) : max_active_(max_active), max_queued_(max_queued) {}

  enum class Admission { Admitted, QueueFull, TimedOut };

  // A held slot; released when destroyed.
  class Slot {
   public:
    explicit Slot(RenderGate* gate) : gate_(gate) {}
    Slot(Slot&& o) noexcept : gate_(o.gate_) { o.gate_ = nullptr; }
    Slot(const Slot&) = delete;
    Slot& operator=(const Slot&) = delete;
    Slot& operator=(Slot&&) = delete;
    ~Slot() {
      if (gate_) gate_->release();
    }

   private:
    RenderGate* gate_;
  };

  // A slot, held until it goes out of scope; none (and *why says why) when
  // the queue is full or the deadline passed while waiting.
  std::optional<Slot> enter(Clock::time_point deadline, Admission* why);

  struct Counters {
    int active = 0, queued = 0;
    uint64_t admitted = 0, refused_full = 0, timed_out = 0;
  };
  Counters counters() const;

 private:
  void release();

  const int max_active_, max_queued_;
  mutable std::mutex mutex_;
  std::condition_variable freed_;
  Counters c_;
};

}  // namespace boxwood
