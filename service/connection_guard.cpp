#include "service/connection_guard.h"

#include <netdb.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>

#include <cstring>

namespace boxwood {

namespace {

std::atomic<ConnectionGuard*> installed{nullptr};

// The peer of socket `fd` as cpp-httplib reports it in Request::remote_addr
// and remote_port (numeric host, port); false if it is not a connected socket.
bool peer_of(int fd, std::string& addr, int& port) {
  sockaddr_storage ss{};
  socklen_t len = sizeof ss;
  if (::getpeername(fd, reinterpret_cast<sockaddr*>(&ss), &len) != 0) return false;
  char host[NI_MAXHOST], serv[NI_MAXSERV];
  if (::getnameinfo(reinterpret_cast<sockaddr*>(&ss), len, host, sizeof host, serv, sizeof serv,
                    NI_NUMERICHOST | NI_NUMERICSERV) != 0)
    return false;
  addr = host;
  port = std::atoi(serv);
  return true;
}

#define BOXWOOD_REFUSAL_BODY "{\"error\":\"too many connections from this client address\"}"
void refuse(int fd) {
  static const char kAnswer[] =
      "HTTP/1.1 429 Too Many Requests\r\nContent-Type: application/json\r\n"
      "Content-Length: 57\r\nRetry-After: 1\r\nConnection: close\r\n\r\n" BOXWOOD_REFUSAL_BODY;
  static_assert(sizeof(BOXWOOD_REFUSAL_BODY) - 1 == 57, "Content-Length");
  // Never blocks the accept loop: a client that does not read loses the answer.
  [[maybe_unused]] ssize_t n = ::send(fd, kAnswer, sizeof kAnswer - 1, MSG_DONTWAIT | MSG_NOSIGNAL);
  ::close(fd);
}
#undef BOXWOOD_REFUSAL_BODY

}  // namespace

ConnectionGuard::ConnectionGuard(double head_deadline_s, int max_per_client, size_t max_head_bytes)
    : head_deadline_(std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(head_deadline_s))),
      max_per_client_(max_per_client),
      max_head_bytes_(max_head_bytes) {}

ConnectionGuard::~ConnectionGuard() {
  ConnectionGuard* self = this;
  installed.compare_exchange_strong(self, nullptr);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  stop_cv_.notify_all();
  if (watchdog_.joinable()) watchdog_.join();
}

void ConnectionGuard::install() {
  if (!watchdog_.joinable()) watchdog_ = std::thread([this] { watch(); });
  installed = this;
}

bool ConnectionGuard::still_open(const Key& key, const Connection& c) {
  std::string addr;
  int port = 0;
  return peer_of(c.fd, addr, port) && addr == key.first && port == key.second;
}

bool ConnectionGuard::admit(int fd) {
  std::string addr;
  int port = 0;
  if (!peer_of(fd, addr, port)) return true;  // not ours to judge (not a TCP peer)
  std::lock_guard<std::mutex> lock(mutex_);
  int from_addr = 0;
  for (auto it = open_.begin(); it != open_.end();) {
    // Closed connections are dropped here and by the watchdog: the library
    // closes sockets without telling anyone. A number reused by `fd` is gone.
    Connection& c = it->second;
    if (c.fd == fd || (c.addr == addr && !still_open(it->first, c))) {
      it = drop(it);
      continue;
    }
    if (c.addr == addr) ++from_addr;
    ++it;
  }
  if (from_addr >= max_per_client_) {
    ++refused_;
    refuse(fd);
    return false;
  }
  open_[{addr, port}] = Connection{fd, addr, Clock::now(), true, 0};
  by_fd_[fd] = {addr, port};
  return true;
}

std::map<ConnectionGuard::Key, ConnectionGuard::Connection>::iterator ConnectionGuard::drop(
    std::map<Key, Connection>::iterator it) {
  auto f = by_fd_.find(it->second.fd);
  if (f != by_fd_.end() && f->second == it->first) by_fd_.erase(f);
  return open_.erase(it);
}

bool ConnectionGuard::read_bytes(int fd, size_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto f = by_fd_.find(fd);
  if (f == by_fd_.end()) return true;
  auto it = open_.find(f->second);
  if (it == open_.end() || !it->second.waiting) return true;
  it->second.head_bytes += n;
  if (it->second.head_bytes <= max_head_bytes_) return true;
  ++oversized_;
  drop(it);
  return false;
}

void ConnectionGuard::head_received(const std::string& addr, int port) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = open_.find({addr, port});
  if (it != open_.end()) it->second.waiting = false;
}

void ConnectionGuard::answered(const std::string& addr, int port) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = open_.find({addr, port});
  if (it != open_.end()) {
    it->second.waiting = true;
    it->second.waiting_since = Clock::now();
    it->second.head_bytes = 0;
  }
}

void ConnectionGuard::watch() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_cv_.wait_for(lock, std::chrono::milliseconds(200), [this] { return stopping_; })) {
    Clock::time_point now = Clock::now();
    for (auto it = open_.begin(); it != open_.end();) {
      Connection& c = it->second;
      if (!still_open(it->first, c)) {
        it = drop(it);
        continue;
      }
      if (c.waiting && now - c.waiting_since > head_deadline_) {
        // The worker's read returns 0; the library then closes the socket.
        ::shutdown(c.fd, SHUT_RDWR);
        ++cut_;
        it = drop(it);
        continue;
      }
      ++it;
    }
  }
}

}  // namespace boxwood

// cpp-httplib's accept loop calls accept(2) and hands the socket to a worker
// with nothing in between; this definition comes before the C library's in
// the process's symbol lookup, so the guard sees each socket first. Refused
// sockets are closed here and the next connection is waited for, as the
// library's loop would (its stop() closes the listening socket, which ends
// the wait with an error, returned as before).
//
// Its listen(2) asks for a backlog of 5 connections (CPPHTTPLIB_LISTEN_BACKLOG,
// compiled into Debian's library): beyond that, a burst of connections — a
// browser opening six, a slow client's dozens — has its SYNs dropped and
// retried a second later, which every other client waits through as well.
// The kernel caps the backlog at net.core.somaxconn.
extern "C" int listen(int fd, int backlog) {
  constexpr int kBacklog = 1024;
  return static_cast<int>(::syscall(SYS_listen, fd, std::max(backlog, kBacklog)));
}

// Its reads, to count each head's bytes: the library bounds a header line's
// length (8 KiB) but not their number, so one connection could otherwise fill
// memory for as long as its head deadline lasts. A head past its bound reads
// as the end of the stream: the library answers 400 and closes.
extern "C" ssize_t recv(int fd, void* buf, size_t n, int flags) {
  ssize_t r = ::recvfrom(fd, buf, n, flags, nullptr, nullptr);
  boxwood::ConnectionGuard* g = boxwood::installed.load();
  if (r > 0 && g && !g->read_bytes(fd, static_cast<size_t>(r))) {
    ::shutdown(fd, SHUT_RD);
    return 0;
  }
  return r;
}

extern "C" int accept(int listener, sockaddr* addr, socklen_t* len) {
  for (;;) {
    int fd = ::accept4(listener, addr, len, 0);
    if (fd < 0) return fd;
    boxwood::ConnectionGuard* g = boxwood::installed.load();
    if (!g || g->admit(fd)) return fd;
  }
}
