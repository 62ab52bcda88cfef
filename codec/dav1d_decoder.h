// dav1d, the fast AV1 decoder, for the temporal units that need no injected reference
// (Av1Decoder takes it until a frame asks for a warp: docs/format.md, "Decoding with dav1d").
// AV1 decoding is exact, so it shows what libaom shows, bit for bit.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "ibr/status.h"

namespace codec {

class Dav1dDecoder {
 public:
  static ibr::StatusOr<std::unique_ptr<Dav1dDecoder>> Create();
  ~Dav1dDecoder();
  Dav1dDecoder(const Dav1dDecoder&) = delete;
  Dav1dDecoder& operator=(const Dav1dDecoder&) = delete;

  // The frame a unit shows: its planes (16-bit samples above 8 bits), valid until the next
  // Decode or the decoder's end.
  struct Picture {
    int width = 0, height = 0, bitDepth = 8;
    bool i444 = false, i420 = false;
    const uint8_t* planes[3] = {};
    ptrdiff_t stride[3] = {};
  };
  // Decodes one temporal unit; kCorrupt (one line) on bytes dav1d refuses or a unit that shows
  // no frame.
  ibr::StatusOr<Picture> Decode(std::span<const uint8_t> unit);
  // Forgets every reference (the next unit must start with a key frame).
  void Flush();

 private:
  struct Impl;
  explicit Dav1dDecoder(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace codec
