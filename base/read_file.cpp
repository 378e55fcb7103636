#include "base/read_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace boxwood {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw std::runtime_error(path + ": " + why);
}

std::string size_text(uint64_t bytes) {
  return bytes % (1 << 20) == 0 ? std::to_string(bytes >> 20) + " MiB"
                                : std::to_string(bytes) + " bytes";
}

[[noreturn]] void too_large(const std::string& path, uint64_t max_bytes, const std::string& what) {
  fail(path, what + " is larger than the limit of " + size_text(max_bytes));
}

void check_stat(const std::string& path, const struct stat& st, uint64_t max_bytes,
                const std::string& what) {
  if (S_ISDIR(st.st_mode)) fail(path, what + " is a folder, not a file");
  if (!S_ISREG(st.st_mode))
    fail(path, what + " is not a regular file (a device, FIFO or socket is refused)");
  if (static_cast<uint64_t>(st.st_size) > max_bytes) too_large(path, max_bytes, what);
}

[[noreturn]] void cannot(const char* verb, const std::string& path, const std::string& what) {
  fail(path, std::string("cannot ") + verb + " " + what + " (" + std::strerror(errno) + ")");
}

// Closes the descriptor on every way out.
struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

void check_regular_file(const std::string& path, uint64_t max_bytes, const std::string& what) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) cannot("open", path, what);
  check_stat(path, st, max_bytes, what);
}

std::string read_regular_file(const std::string& path, uint64_t max_bytes,
                              const std::string& what) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer; the type is then
  // checked on the descriptor itself, so the file cannot be swapped between.
  Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
  if (f.fd < 0) cannot("open", path, what);
  struct stat st;
  if (::fstat(f.fd, &st) != 0) cannot("read", path, what);
  check_stat(path, st, max_bytes, what);
  std::string out;
  out.resize(static_cast<size_t>(st.st_size));
  size_t got = 0;
  while (true) {
    if (got == out.size()) {
      if (out.size() > max_bytes) too_large(path, max_bytes, what);
      out.resize(out.size() + 65536);  // the file grew while we read it
    }
    ssize_t n = ::read(f.fd, out.data() + got, out.size() - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      cannot("read", path, what);
    }
    if (n == 0) break;
    got += static_cast<size_t>(n);
  }
  out.resize(got);
  if (out.size() > max_bytes) too_large(path, max_bytes, what);
  return out;
}

}  // namespace boxwood
