// The client side of an archive: decodes any frame from its I-frame and its residual alone,
// with R_I and no volume, and checks each final image's checksum.
#pragma once

#include <map>
#include <memory>

#include "codec/archive.h"
#include "ibr/decoder.h"

namespace codec {

class ArchiveDecoder {
 public:
  explicit ArchiveDecoder(const ArchiveReader& reader);
  // Frame k's final image. Fails kNotFound when its I-frame is missing from the archive,
  // kCorrupt when a stream is damaged or the checksum differs.
  ibr::StatusOr<ibr::Frame> DecodeFrame(size_t k, ibr::ExtractedImage* extracted = nullptr);

 private:
  const ArchiveReader& reader_;
  ibr::Decoder decoder_;
  std::map<uint32_t, bool> loaded_;  // I-frame ids given to decoder_
};

}  // namespace codec
