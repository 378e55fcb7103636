#include "service/task_queue.h"

namespace boxwood {

BoundedTaskQueue::BoundedTaskQueue(int threads, int max_pending)
    : max_pending_(static_cast<size_t>(max_pending)) {
  for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { work(); });
}

BoundedTaskQueue::~BoundedTaskQueue() {
  shutdown();
}

void BoundedTaskQueue::enqueue(std::function<void()> fn) {
  std::unique_lock lock(mutex_);
  has_room_.wait(lock, [&] { return stopping_ || pending_.size() < max_pending_; });
  // After shutdown the task still runs here: it owns the connection's socket,
  // and only running it closes the socket.
  if (stopping_) {
    lock.unlock();
    fn();
    return;
  }
  pending_.push_back(std::move(fn));
  has_work_.notify_one();
}

void BoundedTaskQueue::shutdown() {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && threads_.empty()) return;
    stopping_ = true;
  }
  has_work_.notify_all();
  has_room_.notify_all();
  for (std::thread& t : threads_)
    if (t.joinable()) t.join();
  threads_.clear();
}

int BoundedTaskQueue::pending() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(pending_.size());
}

int BoundedTaskQueue::busy() const {
  std::lock_guard lock(mutex_);
  return busy_;
}

void BoundedTaskQueue::work() {
  for (;;) {
    std::function<void()> fn;
    {
      std::unique_lock lock(mutex_);
      has_work_.wait(lock, [&] { return stopping_ || !pending_.empty(); });
      if (pending_.empty()) return;  // stopping, and everything queued has run
      fn = std::move(pending_.front());
      pending_.pop_front();
      busy_++;
    }
    has_room_.notify_one();
    fn();
    std::lock_guard lock(mutex_);
    busy_--;
  }
}

}  // namespace boxwood
