// A record of what a render asks of its working set: for each pixel, in
// render order, the blocks (stored clusters, expansions) its rays reach. What
// a search asks for depends only on the scene, the view and the pixel — never
// on what happens to be cached or on which thread runs it — so the record is
// the same for any thread count: each work unit (a tile) records into its own
// buffer, and the buffers are joined in the units' order.
//
// A node source records through note_access(), which does nothing unless the
// calling thread is rendering a unit of a render that traces.
#pragma once
#include <cstdint>
#include <vector>

namespace boxwood {

enum class BlockKind : uint8_t { Stored = 0, Expansion = 1 };

// One access: the block's id (unique within its kind), what it counts against
// the budget, and when. Consecutive accesses of one pixel to the same block
// are one record with a repeat count (the later ones always hit).
struct BlockAccess {
  uint64_t time = 0;  // the pixel's ordinal in render order
  uint64_t block = 0;
  uint64_t bytes = 0;
  BlockKind kind = BlockKind::Stored;
  uint32_t repeats = 1;
};

class AccessTrace {
 public:
  // Sized by the render: one buffer per work unit, `pixels_before[u]` the
  // ordinal of unit u's first pixel.
  void start(std::vector<uint64_t> pixels_before);
  // The joined record, in render order.
  std::vector<BlockAccess> accesses() const;

  // Called by the render on the thread that runs unit `unit`, for each pixel
  // `local` (its index within the unit), and when the unit is done.
  void begin_unit(int unit);
  static void set_pixel(uint64_t local);
  static void end_unit();

 private:
  std::vector<uint64_t> pixels_before_;
  std::vector<std::vector<BlockAccess>> units_;
};

// Records an access of the calling thread's current pixel, if it is tracing.
void note_access(BlockKind kind, uint64_t block, uint64_t bytes);
// Whether the calling thread is tracing (so that a caller may skip working
// out what note_access would be given).
bool access_tracing();

}  // namespace boxwood
