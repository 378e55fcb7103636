// Two bounds on connections that cpp-httplib 0.11 does not have, against slow
// clients (docs/SERVE.md, "Slow clients"):
//  - a deadline for each request head: from the connection's accept, or from
//    the end of its previous answer, to the last line of the next head. The
//    library's timeout is per read, so a client dripping one header line every
//    few seconds would hold a worker thread forever.
//  - at most `max_head_bytes` read for one request head (the library bounds
//    a header line, not their number); past it the connection is closed.
//  - at most `max_per_client` open connections from one client address; more
//    are answered 429 and closed at once, before they take a worker.
//
// The library hands accepted sockets straight to its worker queue, so the
// guard sees them where they are made: it interposes accept(2) (the one
// caller in the server process is cpp-httplib's accept loop), and recv(2) to
// count what each head reads. A watchdog
// thread shuts down the sockets whose head is late; the worker's pending read
// then ends and the library closes the connection as if the client had.
#pragma once
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <thread>

namespace boxwood {

class ConnectionGuard {
 public:
  ConnectionGuard(double head_deadline_s, int max_per_client, size_t max_head_bytes);
  ~ConnectionGuard();  // uninstalls, stops the watchdog
  ConnectionGuard(const ConnectionGuard&) = delete;
  ConnectionGuard& operator=(const ConnectionGuard&) = delete;

  // From now on every socket accept(2) returns in this process passes here.
  // One guard at a time (the `boxwood serve` process has one server).
  void install();

  // A request's head has arrived on the connection from `addr`:`port` (the
  // pre-routing handler), and its answer has been written (the logger).
  void head_received(const std::string& addr, int port);
  void answered(const std::string& addr, int port);

  uint64_t refused() const { return refused_; }
  uint64_t cut() const { return cut_; }
  uint64_t oversized() const { return oversized_; }

  // The interposed accept's step: true keeps socket `fd`, false has closed it
  // (one connection too many from its address).
  bool admit(int fd);
  // The interposed recv's step: `n` bytes read on `fd`; false when they take
  // a head past its bound (the connection is then forgotten).
  bool read_bytes(int fd, size_t n);

 private:
  using Clock = std::chrono::steady_clock;
  using Key = std::pair<std::string, int>;  // client address, port
  struct Connection {
    int fd = -1;
    std::string addr;
    Clock::time_point waiting_since;  // for a head
    bool waiting = true;              // false while a request is being answered
    size_t head_bytes = 0;            // read since the head began
  };

  static bool still_open(const Key& key, const Connection& c);
  void watch();
  std::map<Key, Connection>::iterator drop(std::map<Key, Connection>::iterator it);

  const Clock::duration head_deadline_;
  const int max_per_client_;
  const size_t max_head_bytes_;
  std::mutex mutex_;
  std::condition_variable stop_cv_;
  std::map<Key, Connection> open_;
  std::map<int, Key> by_fd_;
  bool stopping_ = false;
  std::atomic<uint64_t> refused_{0}, cut_{0}, oversized_{0};
  std::thread watchdog_;
};

}  // namespace boxwood
