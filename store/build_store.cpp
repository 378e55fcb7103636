#include "store/build_store.h"

#include <sys/stat.h>

#include <optional>

#include "base/atomic_file.h"
#include "store/store_error.h"

namespace boxwood {

BuildResult build_store(const std::string& dest, const std::function<Scene(GraphSink&)>& make,
                        const StoreWriteOptions& options) {
  std::optional<AtomicFile> file;
  try {
    file.emplace(dest);
  } catch (const std::runtime_error& e) {
    throw StoreError(e.what());
  }
  BuildResult r;
  {
    StoreWriter writer(file->temp_path(), options);
    Scene scene = make(writer);
    writer.finish(scene);
    r.layout = writer.layout();
    r.counts = scene.counts;
  }
  struct stat st;
  if (::stat(file->temp_path().c_str(), &st) == 0) r.file_bytes = static_cast<uint64_t>(st.st_size);
  try {
    file->commit();
  } catch (const std::runtime_error& e) {
    throw StoreError(e.what());
  }
  return r;
}

}  // namespace boxwood
