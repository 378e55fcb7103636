// Little-endian byte streams for the record encoding: a writer, a counter with
// the same interface (to size a record without writing it) and a bounds-checked
// reader that throws StoreError instead of reading past the end.
#pragma once
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "store/store_error.h"

namespace boxwood {

class ByteWriter {
 public:
  void u8(uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void u32(uint32_t v) { fixed(v, 4); }
  void u64(uint64_t v) { fixed(v, 8); }
  void f64(double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    fixed(bits, 8);
  }
  void f32(float v) {
    uint32_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    fixed(bits, 4);
  }
  void varint(uint64_t v) {
    while (v >= 0x80) {
      u8(static_cast<uint8_t>(v | 0x80));
      v >>= 7;
    }
    u8(static_cast<uint8_t>(v));
  }
  void bytes(std::string_view s) { out_.append(s); }
  const std::string& str() const { return out_; }
  std::string take() { return std::move(out_); }

 private:
  void fixed(uint64_t v, int n) {
    for (int i = 0; i < n; ++i) u8(static_cast<uint8_t>(v >> (8 * i)));
  }
  std::string out_;
};

class ByteCounter {
 public:
  void u8(uint8_t) { n_ += 1; }
  void u32(uint32_t) { n_ += 4; }
  void u64(uint64_t) { n_ += 8; }
  void f64(double) { n_ += 8; }
  void f32(float) { n_ += 4; }
  void varint(uint64_t v) {
    do {
      ++n_;
      v >>= 7;
    } while (v);
  }
  void bytes(std::string_view s) { n_ += s.size(); }
  size_t size() const { return n_; }

 private:
  size_t n_ = 0;
};

class ByteReader {
 public:
  // `what` names the data in messages ("store.db: cluster 12").
  ByteReader(std::string_view data, std::string_view what) : data_(data), what_(what) {}

  uint8_t u8() { return static_cast<uint8_t>(fixed(1)); }
  uint32_t u32() { return static_cast<uint32_t>(fixed(4)); }
  uint64_t u64() { return fixed(8); }
  double f64() {
    uint64_t bits = fixed(8);
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  float f32() {
    uint32_t bits = static_cast<uint32_t>(fixed(4));
    float v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  uint64_t varint() {
    uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      uint8_t b = u8();
      v |= static_cast<uint64_t>(b & 0x7F) << shift;
      if (!(b & 0x80)) return v;
    }
    fail("a malformed varint");
  }
  std::string_view bytes(size_t n) {
    need(n);
    std::string_view s = data_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  size_t remaining() const { return data_.size() - pos_; }
  size_t position() const { return pos_; }
  [[noreturn]] void fail(const std::string& why) const {
    throw StoreError(std::string(what_) + ": " + why + " at byte " + std::to_string(pos_));
  }

 private:
  void need(size_t n) const {
    if (n > remaining()) fail("a record runs past the end of its data");
  }
  uint64_t fixed(int n) {
    need(static_cast<size_t>(n));
    uint64_t v = 0;
    for (int i = 0; i < n; ++i)
      v |= static_cast<uint64_t>(static_cast<uint8_t>(data_[pos_ + i])) << (8 * i);
    pos_ += static_cast<size_t>(n);
    return v;
  }

  std::string_view data_;
  std::string_view what_;
  size_t pos_ = 0;
};

}  // namespace boxwood
