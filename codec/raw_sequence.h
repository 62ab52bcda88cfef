// A raw, uncompressed dump of an encoded sequence: every I-frame plane and residual as bytes,
// with exact cameras. For tests and debugging only (the cross-build decoder check reads it);
// the archive format v1 (docs/format.md, issue 4) is what users get.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "ibr/encoder.h"

namespace codec {

struct RawFrame {
  ibr::FrameType type = ibr::FrameType::kIFrame;
  ibr::References references;  // an I-frame's own id as the primary
  ibr::Camera camera;
  uint32_t checksum = 0;
  std::shared_ptr<const ibr::Frame> iframe;  // I-frames
  std::vector<uint8_t> residual;             // predicted frames
};

struct RawSequence {
  ibr::Box3 bounds;
  ibr::PredictionSettings prediction;
  std::vector<RawFrame> frames;
};

RawFrame ToRawFrame(const ibr::EncodedFrame& f);
ibr::Status WriteRawSequence(const RawSequence& seq, const std::string& path);
// Every length is checked against what is left before anything is allocated.
ibr::StatusOr<RawSequence> ReadRawSequence(const std::string& path);

}  // namespace codec
