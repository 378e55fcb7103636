#include "service/store_copy_edit.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "base/atomic_file.h"

namespace boxwood {

namespace {

[[noreturn]] void copy_failed(const std::string& path) {
  throw std::runtime_error(path + ": cannot copy the store for an edit: " + std::strerror(errno));
}

// The bytes of `from` into `to` (which exists): copy_file_range, which the
// kernel may turn into a reflink or a server-side copy, else read and write.
void copy_file(const std::string& from, const std::string& to) {
  int in = ::open(from.c_str(), O_RDONLY | O_CLOEXEC);
  if (in < 0) copy_failed(from);
  int out = ::open(to.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
  if (out < 0) {
    ::close(in);
    copy_failed(from);
  }
  bool ok = true, fallback = false;
  for (;;) {
    ssize_t n = fallback ? 0 : ::copy_file_range(in, nullptr, out, nullptr, 1 << 30, 0);
    if (n < 0 && (errno == EXDEV || errno == ENOSYS || errno == EINVAL || errno == EOPNOTSUPP)) {
      fallback = true;
      continue;
    }
    if (fallback) {
      char buf[1 << 16];
      n = ::read(in, buf, sizeof buf);
      for (ssize_t done = 0; n > 0 && done < n;) {
        ssize_t w = ::write(out, buf + done, static_cast<size_t>(n - done));
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) {
          n = -1;
          break;
        }
        done += w;
      }
    }
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ok = n == 0;
      break;
    }
  }
  int saved = errno;
  ::close(in);
  if (::close(out) != 0) ok = false;
  errno = saved;
  if (!ok) copy_failed(from);
}

}  // namespace

void edit_store_copy(const std::string& path, const std::function<void(StoreEditor&)>& edit) {
  AtomicFile next(path);
  copy_file(path, next.temp_path());
  {
    StoreEditor editor(next.temp_path());
    edit(editor);
  }  // closed: the transaction is in the copy
  next.commit();
}

}  // namespace boxwood
