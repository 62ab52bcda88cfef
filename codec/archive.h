// The archive format v1 (docs/format.md): I-frames and residual frames as length-prefixed,
// CRC-checked chunks, an index for random access, readable up to the last complete frame.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "codec/correction_coder.h"
#include "codec/entropy.h"
#include "codec/frame_payload.h"
#include "codec/residual_coder.h"
#include "ibr/camera.h"
#include "ibr/frame.h"
#include "ibr/image_based_renderer.h"
#include "ibr/status.h"

namespace codec {

// Version 1: the paper's coding (I-frames and residuals). Version 2: the video coding (a VIDC
// chunk, VFRM frames). A reader reads both; a writer writes 1 for the paper's coding.
inline constexpr uint32_t kArchiveVersion = 1;
inline constexpr uint32_t kVideoArchiveVersion = 2;

enum class Coding : uint8_t { kPaper = 0, kVideo = 1 };
inline constexpr uint32_t kMaxArchiveFrames = 10000000;

// What a decoder needs besides the frames, and what ties the archive to its source.
struct ArchiveHeader {
  int width = 0, height = 0;
  ibr::Rgba8 background{0, 0, 0, 0};
  ibr::Box3 bounds;                                 // the scene's bounding volume R_I clips to
  double concavityThreshold = 1.0;                  // mm
  // R_I's rules (ibr::PredictionRuleBits); 0, the paper's, in files written before they existed.
  // The video coding's warp applies its connectivity, never the front rule (Video()).
  uint8_t predictionRules = 0;
  double depthQuantum = ibr::kDefaultDepthQuantum;  // of the I-frames' depth, mm
  uint32_t cachedIFrames = 4;
  uint64_t volumeFingerprint = 0;
  uint64_t transferFunctionFingerprint = 0;
  // How the frames were rendered (transfer function, sample distance, light, source), as JSON:
  // what `ibrac verify` needs to re-render them. Decoders do not read it.
  std::string metaJson;
  // The video coding (version 2): its layout; the anchors' depth uses depthQuantum.
  Coding coding = Coding::kPaper;
  Av1Layout layout = Av1Layout::kYcocgR444x10;
  bool predictedReferences = true;
  bool lossyDepth = true;
  // The warp's own rules (VIDC's fifth byte; absent: both false, as before 2026-12-17): R_I
  // without the silhouette guard, and the rebuilt depth's background from the decoded colour.
  bool warpWithoutGuard = false;
  bool backgroundFromColour = false;
  // The lean VFRM layout (VIDC's sixth byte, since 2026-12-24; absent: false): the frame index
  // implied where it follows the previous frame's, no length for a frame's last field.
  bool leanFrames = false;
  // VIDC frame layout 2 (since 2026-12-24, evening; leanFrames too): each VFRM a short chunk in the
  // archive, a frame's AV1 unit bare where it can be (codec/av1_unit.h) in archive and stream.
  bool shortFrames = false;
  ibr::PredictionSettings Prediction() const;
  VideoStreamInfo Video() const;
  // What the VFRM after `previous` (null: none; `earlier` the two frames before it, newest
  // first) is coded against in this layout.
  VideoPayloadContext FrameContext(const ibr::Camera* previous, uint32_t previousIndex,
                                   const PoseHistory& earlier) const;
};

// The cameras of PoseHistory held by value (newest first); absent ones null.
inline PoseHistory PoseHistoryOf(const std::optional<ibr::Camera> (&cameras)[2]) {
  return {cameras[0] ? &*cameras[0] : nullptr, cameras[1] ? &*cameras[1] : nullptr};
}

// The likely warp's connectivity threshold, in multiples of the scene's (docs/benchmarks.md,
// warp_structure).
inline constexpr double kLikelyThresholdScale = 16;
// A video coding header given the warp's likely rules (docs/format.md, VIDC): no silhouette
// guard, background from the decoded colour (with predicted references), the threshold scaled.
void UseLikelyWarpRules(ArchiveHeader* header);

// True when the file at `path` starts with the archive magic (docs/format.md): what the CLI and
// the GUI use to tell an archive from a volume.
bool IsArchiveFile(const std::string& path);

// The HEAD payload, shared with the network's WLCM message.
std::vector<uint8_t> EncodeHeaderPayload(const ArchiveHeader& header);
ibr::StatusOr<ArchiveHeader> ParseHeaderPayload(std::span<const uint8_t> payload);
// The VIDC payload (the video coding's parameters), shared with the WLCM of protocol 2; parsing
// sets header->coding to kVideo and its layout, references and depth coding.
std::vector<uint8_t> EncodeVideoCodingPayload(const ArchiveHeader& header);
ibr::Status ParseVideoCodingPayload(std::span<const uint8_t> payload, ArchiveHeader* header);

// The ZMET payload (the video coding's META, deflated): the JSON's length u32, then its zlib
// stream; with `dictionary` (VIDC frame layout 2) deflated against kMetaDictionary. Parsing
// reads both and fails kCorrupt on a length above 1 MiB or a stream that does not inflate to it.
std::vector<uint8_t> EncodeCompressedMeta(const std::string& json, bool dictionary = false);
ibr::StatusOr<std::string> ParseCompressedMeta(std::span<const uint8_t> payload);

class ByteWriter;

class ArchiveWriter {
 public:
  // Creates (truncates) the file and writes the header; every Add flushes, so an interrupted
  // export leaves a file that reads up to its last complete frame.
  static ibr::StatusOr<std::unique_ptr<ArchiveWriter>> Create(const std::string& path,
                                                              const ArchiveHeader& header);
  ~ArchiveWriter();
  // `iframe` must be normalized (ibr::NormalizeIFrame).
  // `colorStep` > 1: the lossy colour plane; `iframe` must then already be QuantizeColor'ed.
  ibr::Status AddIFrame(uint32_t frameIndex, uint32_t id, const ibr::Frame& iframe,
                        uint32_t checksum, int colorStep = 1,
                        PlaneCoding coding = kDefaultPlaneCoding);
  // `final` is the final image (residual pixels filled), `order` the possible hits in scanline
  // order, `samples` their RGB. Frames may come in any order (a frame after the I-frame that
  // follows it); each frame index once.
  ibr::Status AddPredicted(uint32_t frameIndex, const ibr::References& references,
                           const ibr::Frame& final, std::span<const uint32_t> order,
                           std::span<const uint8_t> samples, uint32_t checksum,
                           ResidualCoder coder = ResidualCoder::kPredictedZstd);
  // A frame of the video coding (the header's coding must be kVideo).
  ibr::Status AddVideoFrame(const VideoFrame& frame);
  // The error-bounded layer of the frame just added (docs/format.md, CORR).
  ibr::Status AddCorrection(uint32_t frameIndex, const Correction& correction);
  // Writes the index and the end marker.
  ibr::Status Finish();
  uint64_t bytesWritten() const { return offset_; }
  // Bytes of the last frame chunk added (header and checksum included).
  uint64_t lastChunkBytes() const { return lastChunk_; }

 private:
  ibr::Status WriteChunk(uint32_t type, std::span<const uint8_t> payload);
  ibr::Status WriteShortFrameChunk(std::span<const uint8_t> payload);
  ibr::Status WriteSealed(ByteWriter* chunk);
  std::FILE* file_ = nullptr;
  std::string path_;
  uint64_t offset_ = 0, lastChunk_ = 0;
  double depthQuantum_ = ibr::kDefaultDepthQuantum;
  bool objectIds_ = false;  // HEAD rules bit 2: every I-frame carries its object ids
  struct IndexEntry {
    uint8_t type;
    uint32_t frameIndex, id;
    uint64_t offset;
  };
  std::vector<IndexEntry> index_;
  std::optional<ibr::Camera> lastCamera_;  // the newest VFRM's: the next codes its change
  std::optional<ibr::Camera> earlierCameras_[2];  // the two before it (layout 2's predictions)
  uint32_t lastIndex_ = 0;                 // and its frame index
  std::optional<uint32_t> uncorrected_;    // the frame just added, until its CORR
  ArchiveHeader header_;                   // the VFRM layout: ArchiveHeader::FrameContext
  int width_ = 0, height_ = 0;
  Coding coding_ = Coding::kPaper;
};

class ArchiveReader {
 public:
  // Fails only when not even the header can be read (not an archive, unknown version, damaged
  // header). A damaged or truncated body gives every intact frame before the damage, and
  // damage() says what and where.
  static ibr::StatusOr<std::unique_ptr<ArchiveReader>> Open(const std::string& path);
  // The same from bytes in memory (`name` for the messages); the reader copies what it keeps.
  static ibr::StatusOr<std::unique_ptr<ArchiveReader>> FromBytes(std::span<const uint8_t> bytes,
                                                                 const std::string& name);
  const ArchiveHeader& header() const { return header_; }
  size_t frameCount() const { return frames_.size(); }
  // In display order (by frame index), whatever order the file stores them in.
  const StoredFrame& frame(size_t k) const { return frames_[k]; }
  // Index of the stored I-frame with this id, or -1.
  int FindIFrame(uint32_t id) const;
  bool complete() const { return complete_; }
  const ibr::Status& damage() const { return damage_; }
  uint64_t fileBytes() const { return fileBytes_; }
  // Decodes I-frame k's planes.
  ibr::StatusOr<ibr::Frame> DecodeIFrame(size_t k) const;

 private:
  struct ChunkState;
  // The chunks after HEAD, each fails kCorrupt with the damage (the frames before it are kept).
  ibr::Status AddFrame(uint32_t type, std::span<const uint8_t> payload, uint64_t at,
                       uint64_t chunkBytes, ChunkState* state);
  ibr::Status AddCorrection(std::span<const uint8_t> payload, uint64_t at);
  ibr::Status ReadIndex(std::span<const uint8_t> payload, uint64_t at, ChunkState* state);
  bool IndexMatches(const std::vector<std::pair<uint32_t, uint64_t>>& index) const;
  ArchiveHeader header_;
  std::vector<StoredFrame> frames_;
  bool complete_ = false;
  ibr::Status damage_;
  uint64_t fileBytes_ = 0;
};

}  // namespace codec
