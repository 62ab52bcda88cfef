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

std::vector<uint8_t> DeflateWithDictionary(std::span<const uint8_t> data,
                                           std::span<const uint8_t> dictionary) {
  z_stream z{};
  if (deflateInit(&z, 9) != Z_OK) return {};
  std::vector<uint8_t> out(deflateBound(&z, static_cast<uLong>(data.size())));
  z.next_in = const_cast<Bytef*>(data.data());
  z.avail_in = static_cast<uInt>(data.size());
  z.next_out = out.data();
  z.avail_out = static_cast<uInt>(out.size());
  const bool ok =
      deflateSetDictionary(&z, dictionary.data(), static_cast<uInt>(dictionary.size())) == Z_OK &&
      deflate(&z, Z_FINISH) == Z_STREAM_END;
  out.resize(ok ? z.total_out : 0);
  deflateEnd(&z);
  return out;
}

Status InflateWithDictionary(std::span<const uint8_t> data, std::span<const uint8_t> dictionary,
                             size_t expectedSize, std::vector<uint8_t>* out) {
  out->assign(expectedSize + 1, 0);  // one more: a stream that inflates to more is damage
  z_stream z{};
  if (inflateInit(&z) != Z_OK) return Status(StatusCode::kCorrupt, "zlib cannot start");
  z.next_in = const_cast<Bytef*>(data.data());
  z.avail_in = static_cast<uInt>(data.size());
  z.next_out = out->data();
  z.avail_out = static_cast<uInt>(out->size());
  int rc = inflate(&z, Z_FINISH);
  if (rc == Z_NEED_DICT &&
      z.adler == adler32(adler32(0, nullptr, 0), dictionary.data(),
                         static_cast<uInt>(dictionary.size())) &&
      inflateSetDictionary(&z, dictionary.data(), static_cast<uInt>(dictionary.size())) == Z_OK)
    rc = inflate(&z, Z_FINISH);
  const bool ok = rc == Z_STREAM_END && z.total_out == expectedSize && z.avail_in == 0;
  inflateEnd(&z);
  out->resize(expectedSize);
  return ok ? Status::Ok()
            : Status(StatusCode::kCorrupt, "zlib stream damaged, of the wrong size or dictionary");
}

}  // namespace codec
