// A file that appears at its destination whole or not at all, even across a
// crash: it is written as a temporary of a unique name in the destination's
// folder, synced, renamed over the destination, and the folder synced.
#pragma once
#include <string>
#include <string_view>

namespace boxwood {

class AtomicFile {
 public:
  // Creates the temporary (empty, with the permissions of any new file), and
  // first removes temporaries of the same destination that a killed process
  // left behind. Throws std::runtime_error.
  explicit AtomicFile(std::string dest);
  // Removes the temporary unless committed.
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // Where to write: `.NAME.tmp-HOST-PID-XXXXXX` beside the destination.
  const std::string& temp_path() const { return tmp_; }
  const std::string& dest() const { return dest_; }
  // Writes `bytes` as the temporary's whole content. Throws std::runtime_error.
  void write(std::string_view bytes);
  // Syncs the temporary, renames it over the destination and syncs the
  // folder. Throws std::runtime_error (the temporary is then removed).
  void commit();

 private:
  std::string dest_, tmp_;
  bool committed_ = false;
};

// Throws std::invalid_argument when `dest` names a folder, or its folder does
// not exist or is not writable: checked before a long render, not after.
void check_destination(const std::string& dest);

// `bytes` at `dest`, atomically. Throws std::runtime_error naming `dest`.
void write_file_atomically(const std::string& dest, std::string_view bytes);

}  // namespace boxwood
