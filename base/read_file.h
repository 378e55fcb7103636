// Reading a file a scene or a request names, which may be anything: only a
// regular file is read (a device such as /dev/zero, a FIFO, a socket or a
// folder is refused at once, without blocking), and only up to a size.
#pragma once
#include <cstdint>
#include <string>

namespace boxwood {

// The whole of the regular file at `path`, at most `max_bytes` of it. Throws
// std::runtime_error "PATH: cannot open WHAT (reason)", "PATH: WHAT is not a
// regular file (...)", "PATH: WHAT is larger than the limit of N MiB".
std::string read_regular_file(const std::string& path, uint64_t max_bytes, const std::string& what);

// Throws as read_regular_file would, without reading: for files a library
// opens itself (SQLite, OpenVDB).
void check_regular_file(const std::string& path, uint64_t max_bytes, const std::string& what);

}  // namespace boxwood
