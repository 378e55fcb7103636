#include "base/atomic_file.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <stdexcept>

#include "base/paths.h"

namespace boxwood {

namespace {

[[noreturn]] void sys_fail(const std::string& what) {
  throw std::runtime_error(what + ": " + std::strerror(errno));
}

void sync_path(const std::string& path, int flags, const std::string& what) {
  int fd = ::open(path.c_str(), flags);
  if (fd < 0) sys_fail(what);
  int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) sys_fail(what);
}

// This machine's name: a folder may be shared by several (a cluster's).
std::string host_name() {
  char h[256] = {};
  if (::gethostname(h, sizeof h - 1) != 0 || !h[0]) return "host";
  for (char* c = h; *c; ++c)
    if (*c == '/' || *c == '-') *c = '_';
  return h;
}

// Temporaries are named .NAME.tmp-HOST-PID-XXXXXX: one of this host whose
// process is gone was left by a kill or a crash, and nobody will finish it.
void remove_orphans(const std::string& folder, const std::string& prefix) {
  DIR* d = ::opendir(folder.c_str());
  if (!d) return;
  while (const dirent* e = ::readdir(d)) {
    std::string_view name = e->d_name;
    if (name.substr(0, prefix.size()) != prefix) continue;
    std::string_view rest = name.substr(prefix.size());
    long pid = 0;
    auto [end, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), pid);
    if (ec != std::errc() || end == rest.data() || *end != '-' || pid <= 0) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive, or not ours
    ::unlink((folder + "/" + std::string(name)).c_str());
  }
  ::closedir(d);
}

}  // namespace

void check_destination(const std::string& dest) {
  std::string folder = folder_of(dest);
  if (dest.empty() || dest.back() == '/' || ::access(folder.c_str(), W_OK) != 0)
    throw std::invalid_argument(dest +
                                ": cannot be written (its folder does not exist or is "
                                "not writable)");
}

AtomicFile::AtomicFile(std::string dest) : dest_(std::move(dest)) {
  struct stat st;
  if (::stat(dest_.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw std::runtime_error(dest_ + ": is a folder");
  std::string folder = folder_of(dest_);
  std::string prefix(".");
  prefix.append(base_of(dest_)).append(".tmp-").append(host_name()).append("-");
  remove_orphans(folder, prefix);
  tmp_ = folder + "/" + prefix + std::to_string(::getpid()) + "-XXXXXX";
  int fd = ::mkstemp(tmp_.data());
  if (fd < 0) sys_fail(dest_ + ": cannot create a temporary file in its folder");
  // mkstemp makes it private; the file gets the permissions of any new file.
  mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  ::close(fd);
}

AtomicFile::~AtomicFile() {
  if (!committed_) ::unlink(tmp_.c_str());
}

void AtomicFile::commit() {
  sync_path(tmp_, O_RDONLY, dest_ + ": cannot sync the new file");
  if (::rename(tmp_.c_str(), dest_.c_str()) != 0) sys_fail(dest_ + ": cannot rename into place");
  committed_ = true;
  std::string folder = folder_of(dest_);
  sync_path(folder, O_RDONLY | O_DIRECTORY, folder + ": cannot sync the folder");
}

void AtomicFile::write(std::string_view bytes) {
  int fd = ::open(tmp_.c_str(), O_WRONLY | O_TRUNC);
  if (fd < 0) sys_fail(dest_ + ": cannot write");
  while (!bytes.empty()) {
    ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      sys_fail(dest_ + ": cannot write");
    }
    bytes.remove_prefix(static_cast<size_t>(n));
  }
  if (::close(fd) != 0) sys_fail(dest_ + ": cannot write");
}

void write_file_atomically(const std::string& dest, std::string_view bytes) {
  AtomicFile f(dest);
  f.write(bytes);
  f.commit();
}

}  // namespace boxwood
