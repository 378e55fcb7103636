// The constants of the store format (docs/STORE.md) and what a node id means in
// it: its place, cluster << 16 | slot.
#pragma once
#include <cstdint>

#include "core/node.h"

namespace boxwood {

// 2: terminal records carry their normal plane (interpolated vertex normals).
// 3: terminal records name their kind (box, normal plane, voxel cells, fog).
// 4: face arrays (a mesh leaf's faces in one terminal record, no node per
//    face); an edge's map may be the identity, written as nothing.
// 5: VDB grids as blocks (a level-1 node's leaves in one terminal, walked by
//    a DDA) and the effects' volume step and cutoff.
// 6: a face array's faces in single precision (their maps, rectangles and
//    bounds are floats in memory: core/face_array.h), written as f32.
constexpr int kStoreFormatVersion = 6;
constexpr const char* kStoreFormatName = "boxwood-store";
constexpr uint32_t kStoreApplicationId = 0x426F7877;  // "Boxw"
constexpr uint32_t kClusterMagic = 0x4C435842;        // "BXCL" little-endian
constexpr int kStorePageSize = 16384;

constexpr int kSlotBits = 16;
constexpr uint64_t kMaxSlots = uint64_t{1} << kSlotBits;
// Cluster ids stay below 2^47, so stored ids never set bit 63 (derived ids do).
constexpr uint64_t kMaxClusterId = (uint64_t{1} << (63 - kSlotBits)) - 1;

constexpr NodeId stored_id(uint64_t cluster, uint64_t slot) {
  return cluster << kSlotBits | slot;
}
constexpr uint64_t cluster_of(NodeId id) {
  return id >> kSlotBits;
}
constexpr uint32_t slot_of(NodeId id) {
  return static_cast<uint32_t>(id & (kMaxSlots - 1));
}

}  // namespace boxwood
