// cpp-httplib's connection queue. Its own ThreadPool queues accepted
// connections without bound; this one holds at most `max_pending`, and when
// that is full the accept loop waits here, so further connections stay in the
// kernel's listen backlog instead of in our memory.
#pragma once
#include <httplib.h>

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace boxwood {

class BoundedTaskQueue final : public httplib::TaskQueue {
 public:
  BoundedTaskQueue(int threads, int max_pending);
  ~BoundedTaskQueue() override;

  void enqueue(std::function<void()> fn) override;
  void shutdown() override;

  // Connections waiting for a worker, and workers busy with one.
  int pending() const;
  int busy() const;

 private:
  void work();

  const size_t max_pending_;
  mutable std::mutex mutex_;
  std::condition_variable has_work_, has_room_;
  std::deque<std::function<void()>> pending_;
  std::vector<std::thread> threads_;
  int busy_ = 0;
  bool stopping_ = false;
};

}  // namespace boxwood
