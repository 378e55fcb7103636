#include "store/access_trace_file.h"

#include <fstream>
#include <sstream>
#include <unordered_map>

#include "base/atomic_file.h"
#include "store/bytes.h"
#include "store/crc32.h"

namespace boxwood {

namespace {

constexpr uint32_t kTraceMagic = 0x54415842;  // "BXAT" little-endian
constexpr uint32_t kTraceVersion = 1;

struct BlockKey {
  BlockKind kind;
  uint64_t id;
  bool operator==(const BlockKey&) const = default;
};
struct BlockKeyHash {
  size_t operator()(const BlockKey& k) const {
    return std::hash<uint64_t>{}(k.id * 2 + static_cast<uint64_t>(k.kind));
  }
};

}  // namespace

std::string encode_access_trace(const AccessTraceFile& t) {
  ByteWriter out;
  out.u32(kTraceMagic);
  out.u32(kTraceVersion);
  out.u64(t.pixels);
  out.u64(t.accesses.size());
  std::unordered_map<BlockKey, uint64_t, BlockKeyHash> seen;  // block → order of first appearance
  uint64_t time = 0;
  for (const BlockAccess& a : t.accesses) {
    out.varint(a.time - time);
    time = a.time;
    auto [it, fresh] = seen.try_emplace({a.kind, a.block}, seen.size());
    if (fresh) {
      out.varint(0);
      out.u8(static_cast<uint8_t>(a.kind));
      out.varint(a.block);
      out.varint(a.bytes);
    } else {
      out.varint(it->second + 1);
    }
    out.varint(a.repeats - 1);
  }
  out.u32(crc32(out.str()));
  return out.take();
}

AccessTraceFile decode_access_trace(std::string_view bytes, const std::string& what) {
  if (bytes.size() < 28) throw StoreError(what + ": not an access trace (too short)");
  std::string_view body = bytes.substr(0, bytes.size() - 4);
  ByteReader tail(bytes.substr(bytes.size() - 4), what);
  ByteReader in(body, what);
  if (in.u32() != kTraceMagic) throw StoreError(what + ": not an access trace (bad magic)");
  if (uint32_t v = in.u32(); v != kTraceVersion)
    throw StoreError(what + ": access trace version " + std::to_string(v) +
                     ", but this build reads " + std::to_string(kTraceVersion));
  if (crc32(body) != tail.u32()) throw StoreError(what + ": damaged (checksum mismatch)");
  AccessTraceFile t;
  t.pixels = in.u64();
  uint64_t n = in.u64();
  if (n > in.remaining() / 3) in.fail("a record count larger than the file");  // 3 bytes at least
  t.accesses.reserve(static_cast<size_t>(n));
  struct Known {
    BlockKind kind;
    uint64_t id, bytes;
  };
  std::vector<Known> blocks;
  uint64_t time = 0;
  for (uint64_t i = 0; i < n; ++i) {
    BlockAccess a;
    uint64_t dt = in.varint();
    if (dt >= t.pixels - time) in.fail("a record past the render's last pixel");
    time += dt;
    a.time = time;
    uint64_t code = in.varint();
    if (code == 0) {
      uint8_t kind = in.u8();
      if (kind > static_cast<uint8_t>(BlockKind::Expansion)) in.fail("an unknown block kind");
      blocks.push_back({static_cast<BlockKind>(kind), in.varint(), in.varint()});
    } else if (code > blocks.size()) {
      in.fail("a record naming a block not seen before");
    }
    const Known& b = blocks[code == 0 ? blocks.size() - 1 : code - 1];
    a.kind = b.kind;
    a.block = b.id;
    a.bytes = b.bytes;
    uint64_t more = in.varint();
    if (more >= 0xFFFFFFFFu) in.fail("a repeat count out of range");
    a.repeats = static_cast<uint32_t>(more + 1);
    t.accesses.push_back(a);
  }
  if (in.remaining() != 0) in.fail("bytes after the last record");
  return t;
}

void write_access_trace(const std::string& path, const AccessTraceFile& t) {
  try {
    write_file_atomically(path, encode_access_trace(t));
  } catch (const std::runtime_error& e) {
    throw StoreError(e.what());
  }
}

AccessTraceFile read_access_trace(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw StoreError(path + ": cannot open the access trace");
  std::stringstream ss;
  ss << in.rdbuf();
  return decode_access_trace(ss.str(), path);
}

}  // namespace boxwood
