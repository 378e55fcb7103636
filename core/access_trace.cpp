#include "core/access_trace.h"

#include <cstddef>

namespace boxwood {

namespace {

// The unit buffer and pixel of the thread's current unit; null when the
// thread is not rendering a traced unit.
struct Recording {
  std::vector<BlockAccess>* out = nullptr;
  uint64_t base = 0;  // the unit's first pixel ordinal
  uint64_t time = 0;
};
thread_local Recording current;

}  // namespace

void AccessTrace::start(std::vector<uint64_t> pixels_before) {
  pixels_before_ = std::move(pixels_before);
  units_.assign(pixels_before_.size(), {});
}

void AccessTrace::begin_unit(int unit) {
  current.out = &units_.at(static_cast<size_t>(unit));
  current.base = current.time = pixels_before_[static_cast<size_t>(unit)];
}

void AccessTrace::set_pixel(uint64_t local) {
  current.time = current.base + local;
}

void AccessTrace::end_unit() {
  current = {};
}

std::vector<BlockAccess> AccessTrace::accesses() const {
  size_t n = 0;
  for (const auto& u : units_) n += u.size();
  std::vector<BlockAccess> out;
  out.reserve(n);
  for (const auto& u : units_) out.insert(out.end(), u.begin(), u.end());
  return out;
}

bool access_tracing() {
  return current.out != nullptr;
}

void note_access(BlockKind kind, uint64_t block, uint64_t bytes) {
  if (!current.out) return;
  std::vector<BlockAccess>& out = *current.out;
  if (!out.empty()) {
    BlockAccess& last = out.back();
    if (last.time == current.time && last.block == block && last.kind == kind) {
      ++last.repeats;
      return;
    }
  }
  out.push_back({current.time, block, bytes, kind, 1});
}

}  // namespace boxwood
