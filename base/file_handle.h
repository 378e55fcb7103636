// A C stream that closes itself: for the files written or read in large
// sequential pieces (image bands, shard tiles), where stdio's buffer is what
// is wanted and iostreams add nothing.
#pragma once
#include <cstdio>
#include <memory>
#include <string>

namespace boxwood {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using FileHandle = std::unique_ptr<std::FILE, FileCloser>;

// fopen with a buffer of `buffer` bytes; null (errno set) when it cannot be
// opened.
inline FileHandle open_file(const std::string& path, const char* mode, size_t buffer = 1 << 20) {
  FileHandle f(std::fopen(path.c_str(), mode));
  if (f) std::setvbuf(f.get(), nullptr, _IOFBF, buffer);
  return f;
}

// Closes `f`, reporting whether everything buffered reached the file.
inline bool close_file(FileHandle& f) {
  return std::fclose(f.release()) == 0;
}

}  // namespace boxwood
