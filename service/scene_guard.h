// Readers and the editor of one scene. Requests that read a scene's nodes
// hold it shared; an edit holds it alone, so no render reads a store while it
// is rewritten and every render runs wholly before or after an edit. Waiting
// writers go first (new readers wait behind them), so a steady stream of tile
// requests cannot starve the editor.
#pragma once
#include <condition_variable>
#include <mutex>

namespace boxwood {

class SceneGuard {
 public:
  void lock_shared() {
    std::unique_lock l(m_);
    cv_.wait(l, [&] { return !writing_ && waiting_writers_ == 0; });
    readers_++;
  }
  void unlock_shared() {
    std::lock_guard l(m_);
    if (--readers_ == 0) cv_.notify_all();
  }
  void lock() {
    std::unique_lock l(m_);
    waiting_writers_++;
    cv_.wait(l, [&] { return !writing_ && readers_ == 0; });
    waiting_writers_--;
    writing_ = true;
  }
  void unlock() {
    std::lock_guard l(m_);
    writing_ = false;
    cv_.notify_all();
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  int readers_ = 0, waiting_writers_ = 0;
  bool writing_ = false;
};

}  // namespace boxwood
