// The entropy stage behind every plane and residual coder: zlib (deflate) or zstd, with the
// decoded size bounded by the caller so a damaged stream can never allocate without limit.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "ibr/status.h"

namespace codec {

enum class Entropy : uint8_t { kZlib = 1, kZstd = 2 };

std::vector<uint8_t> Compress(std::span<const uint8_t> data, Entropy method);
// Fails kCorrupt when the stream is damaged or does not inflate to exactly `expectedSize` bytes.
ibr::Status Decompress(std::span<const uint8_t> data, Entropy method, size_t expectedSize,
                       std::vector<uint8_t>* out);

}  // namespace codec
