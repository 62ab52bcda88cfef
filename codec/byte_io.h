// Little-endian byte writing and bounds-checked reading for every coder of the codec.
#pragma once

#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "ibr/status.h"

namespace codec {

class ByteWriter {
 public:
  ByteWriter() { bytes_.reserve(256); }  // also quiets a false GCC 12 -Wstringop-overflow
  void U8(uint8_t v) { bytes_.push_back(v); }
  void U32(uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void U64(uint64_t v) {
    for (int i = 0; i < 8; ++i) bytes_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void F64(double v) {  // the exact IEEE 754 bits
    uint64_t b;
    std::memcpy(&b, &v, 8);
    U64(b);
  }
  void F32(float v) {
    uint32_t b;
    std::memcpy(&b, &v, 4);
    U32(b);
  }
  // LEB128: seven bits a byte, low first, the top bit set on every byte but the last.
  void Varint(uint32_t v) {
    for (; v >= 0x80; v >>= 7) bytes_.push_back(static_cast<uint8_t>(v | 0x80));
    bytes_.push_back(static_cast<uint8_t>(v));
  }
  void Bytes(std::span<const uint8_t> b) {
    if (!b.empty()) bytes_.insert(bytes_.end(), b.begin(), b.end());
  }
  std::vector<uint8_t>& bytes() { return bytes_; }

 private:
  std::vector<uint8_t> bytes_;
};

// Every read checks what is left; after the first failure all reads fail (kNeedMoreBytes).
class ByteReader {
 public:
  explicit ByteReader(std::span<const uint8_t> bytes) : bytes_(bytes) {}
  size_t remaining() const { return bytes_.size() - pos_; }
  bool ok() const { return ok_; }
  ibr::Status status(const std::string& what) const {
    return ok_ ? ibr::Status::Ok()
               : ibr::Status(ibr::StatusCode::kNeedMoreBytes, what + ": data ends early");
  }
  bool Take(size_t n, const uint8_t** p) {
    if (!ok_ || n > remaining()) {
      ok_ = false;
      return false;
    }
    *p = bytes_.data() + pos_;
    pos_ += n;
    return true;
  }
  uint8_t U8() {
    const uint8_t* p;
    return Take(1, &p) ? p[0] : 0;
  }
  uint32_t U32() {
    const uint8_t* p;
    if (!Take(4, &p)) return 0;
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(p[i]) << (8 * i);
    return v;
  }
  uint64_t U64() {
    const uint8_t* p;
    if (!Take(8, &p)) return 0;
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
    return v;
  }
  // A LEB128 u32 in its shortest form; anything else (more than 5 bytes, a value above 2^32 - 1,
  // a superfluous zero byte) fails the reader like data that ends early (ok() false).
  uint32_t Varint() {
    uint64_t v = 0;
    for (int i = 0; i < 5; ++i) {
      const uint8_t b = U8();
      if (!ok_) return 0;
      v |= static_cast<uint64_t>(b & 0x7f) << (7 * i);
      if (!(b & 0x80)) {
        if ((i > 0 && b == 0) || v > 0xffffffffu) break;
        return static_cast<uint32_t>(v);
      }
    }
    ok_ = false;
    return 0;
  }
  double F64() {
    uint64_t b = U64();
    double v;
    std::memcpy(&v, &b, 8);
    return v;
  }
  float F32() {
    uint32_t b = U32();
    float v;
    std::memcpy(&v, &b, 4);
    return v;
  }

 private:
  std::span<const uint8_t> bytes_;
  size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace codec
