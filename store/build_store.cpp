#include "store/build_store.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "store/store_error.h"

namespace boxwood {

namespace {

std::string folder_of(const std::string& path) {
  size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

std::string base_of(const std::string& path) {
  size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

[[noreturn]] void sys_fail(const std::string& what) {
  throw StoreError(what + ": " + std::strerror(errno));
}

// A fresh, empty file beside `dest`, its name saying what it is.
std::string make_temporary(const std::string& dest) {
  std::string tmpl = folder_of(dest) + "/." + base_of(dest) + ".tmp-XXXXXX";
  int fd = ::mkstemp(tmpl.data());
  if (fd < 0) sys_fail(dest + ": cannot create a temporary file in its folder");
  // mkstemp makes it private; a store gets the permissions of any new file.
  mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  ::close(fd);
  return tmpl;
}

void sync_path(const std::string& path, int flags, const std::string& what) {
  int fd = ::open(path.c_str(), flags);
  if (fd < 0) sys_fail(what);
  int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) sys_fail(what);
}

}  // namespace

BuildResult build_store(const std::string& dest, const std::function<Scene(GraphSink&)>& make,
                        const StoreWriteOptions& options) {
  struct stat st;
  if (::stat(dest.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw StoreError(dest + ": is a folder");
  std::string tmp = make_temporary(dest);
  try {
    BuildResult r;
    StoreWriter writer(tmp, options);
    Scene scene = make(writer);
    writer.finish(scene);
    r.layout = writer.layout();
    r.counts = scene.counts;
    sync_path(tmp, O_RDONLY, tmp + ": cannot sync");
    if (::stat(tmp.c_str(), &st) == 0) r.file_bytes = static_cast<uint64_t>(st.st_size);
    if (::rename(tmp.c_str(), dest.c_str()) != 0)
      sys_fail(dest + ": cannot rename the new store into place");
    sync_path(folder_of(dest), O_RDONLY | O_DIRECTORY,
              folder_of(dest) + ": cannot sync the folder");
    return r;
  } catch (...) {
    ::unlink(tmp.c_str());
    throw;
  }
}

}  // namespace boxwood
