// Two bounds on connections that cpp-httplib 0.11 does not have, against slow
// clients (docs/SERVE.md, "Slow clients"):
//  - a deadline for each request head: from the connection's accept, or from
//    the end of its previous answer, to the last line of the next head. The
//    library's timeout is per read, so a client dripping one header line every
//    few seconds would hold a worker thread forever.
//  - at most `max_per_client` open connections from one client address; more
//    are answered 429 and closed at once, before they take a worker.
//
// The library hands accepted sockets straight to its worker queue, so the
// guard sees them where they are made: it interposes accept(2) (the one
// caller in the server process is cpp-httplib's accept loop). A watchdog
// thread shuts down the sockets whose head is late; the worker's pending read
// then ends and the library closes the connection as if the client had.
#pragma once
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <thread>

namespace boxwood {

class ConnectionGuard {
 public:
  ConnectionGuard(double head_deadline_s, int max_per_client);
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

  // The interposed accept's step: true keeps socket `fd`, false has closed it
  // (one connection too many from its address).
  bool admit(int fd);

 private:
  using Clock = std::chrono::steady_clock;
  using Key = std::pair<std::string, int>;  // client address, port
  struct Connection {
    int fd = -1;
    std::string addr;
    Clock::time_point waiting_since;  // for a head
    bool waiting = true;              // false while a request is being answered
  };

  static bool still_open(const Key& key, const Connection& c);
  void watch();

  const Clock::duration head_deadline_;
  const int max_per_client_;
  std::mutex mutex_;
  std::condition_variable stop_cv_;
  std::map<Key, Connection> open_;
  bool stopping_ = false;
  std::atomic<uint64_t> refused_{0}, cut_{0};
  std::thread watchdog_;
};

}  // namespace boxwood
