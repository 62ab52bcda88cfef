#include "codec/entropy.h"

#include <zlib.h>
#include <zstd.h>

#include <string>

namespace codec {

using ibr::Status;
using ibr::StatusCode;

std::vector<uint8_t> Compress(std::span<const uint8_t> data, Entropy method, int level) {
  if (method == Entropy::kZstd) {
    std::vector<uint8_t> out(ZSTD_compressBound(data.size()));
    size_t n = ZSTD_compress(out.data(), out.size(), data.data(), data.size(), level);
    out.resize(ZSTD_isError(n) ? 0 : n);
    return out;
  }
  uLongf bound = compressBound(static_cast<uLong>(data.size()));
  std::vector<uint8_t> out(bound);
  if (compress2(out.data(), &bound, data.data(), static_cast<uLong>(data.size()), 9) != Z_OK)
    return {};
  out.resize(bound);
  return out;
}

Status Decompress(std::span<const uint8_t> data, Entropy method, size_t expectedSize,
                  std::vector<uint8_t>* out) {
  out->assign(expectedSize, 0);
  if (method == Entropy::kZstd) {
    unsigned long long size = ZSTD_getFrameContentSize(data.data(), data.size());
    if (size == ZSTD_CONTENTSIZE_ERROR || size != expectedSize)
      return Status(StatusCode::kCorrupt, "zstd stream damaged or of the wrong size");
    size_t n = ZSTD_decompress(out->data(), out->size(), data.data(), data.size());
    if (ZSTD_isError(n) || n != expectedSize)
      return Status(StatusCode::kCorrupt, "zstd stream damaged");
    return Status::Ok();
  }
  if (method != Entropy::kZlib) return Status(StatusCode::kCorrupt, "unknown entropy coder");
  uLongf size = static_cast<uLongf>(expectedSize);
  uLong consumed = static_cast<uLong>(data.size());
  int rc = uncompress2(out->data(), &size, data.data(), &consumed);
  if (rc != Z_OK || size != expectedSize)
    return Status(StatusCode::kCorrupt,
                  "zlib stream damaged or of the wrong size (" + std::to_string(rc) + ")");
  // uncompress stops at the stream's end: bytes after it are damage too.
  if (consumed != data.size())
    return Status(StatusCode::kCorrupt, "zlib stream followed by stray bytes");
  return Status::Ok();
}

}  // namespace codec
