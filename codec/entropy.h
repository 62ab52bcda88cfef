// The entropy stage behind every plane and residual coder: zlib (deflate) or zstd, with the
// decoded size bounded by the caller so a damaged stream can never allocate without limit.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "ibr/status.h"

namespace codec {

enum class Entropy : uint8_t { kZlib = 1, kZstd = 2 };

// `level`: zstd's level (1..22), ignored by zlib (always 9). I-frame planes use 12, residuals
// 15 (sizes and times against 3..19 measured in docs/format.md).
std::vector<uint8_t> Compress(std::span<const uint8_t> data, Entropy method, int level = 12);
// Fails kCorrupt when the stream is damaged or does not inflate to exactly `expectedSize` bytes.
ibr::Status Decompress(std::span<const uint8_t> data, Entropy method, size_t expectedSize,
                       std::vector<uint8_t>* out);
// zlib at level 9 with a preset dictionary (the stream names it by its Adler-32, RFC 1950).
std::vector<uint8_t> DeflateWithDictionary(std::span<const uint8_t> data,
                                           std::span<const uint8_t> dictionary);
// A zlib stream with or without a preset dictionary; one that names another dictionary than
// `dictionary` fails kCorrupt, as Decompress fails.
ibr::Status InflateWithDictionary(std::span<const uint8_t> data,
                                  std::span<const uint8_t> dictionary, size_t expectedSize,
                                  std::vector<uint8_t>* out);

}  // namespace codec
