#include "codec/archive.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <set>

#include "codec/byte_io.h"
#include "codec/camera_coder.h"
#include "codec/entropy.h"
#include "codec/frame_payload.h"
#include "codec/meta_dictionary.h"
#include "codec/plane_coder.h"
#include "ibr/checksum.h"

namespace codec {

using ibr::Status;
using ibr::StatusCode;

namespace {

constexpr uint8_t kMagic[8] = {'I', 'B', 'R', 'A', 'C', '\r', '\n', 0x1a};
constexpr size_t kFileHeaderBytes = 12;  // magic + version
constexpr size_t kChunkOverhead = 12;    // type + length + CRC
// A fuzzing build (-DIBRAC_FUZZ_NO_CRC, the libFuzzer targets only) lets mutated chunks through
// to the parsers and decoders behind the CRC, as libjxl and draco do; never in a shipped build.
#ifdef IBRAC_FUZZ_NO_CRC
constexpr bool kCheckCrc = false;
#else
constexpr bool kCheckCrc = true;
#endif

constexpr uint32_t FourCC(const char (&s)[5]) {
  return static_cast<uint32_t>(s[0]) | static_cast<uint32_t>(s[1]) << 8 |
         static_cast<uint32_t>(s[2]) << 16 | static_cast<uint32_t>(s[3]) << 24;
}
constexpr uint32_t kHead = FourCC("HEAD"), kIFrm = FourCC("IFRM"), kPFrm = FourCC("PFRM"),
                   kIndx = FourCC("INDX"), kDone = FourCC("DONE"), kMeta = FourCC("META"),
                   kCorr = FourCC("CORR"), kVidc = FourCC("VIDC"), kVFrm = FourCC("VFRM"),
                   kZmet = FourCC("ZMET");
constexpr uint32_t kMaxMetaBytes = 1u << 20;
// A short chunk (docs/format.md, VIDC frame layout 2): a VFRM as tag, LEB128 length, payload,
// CRC. The tag is no chunk type's first byte (those are ASCII).
constexpr uint8_t kShortVFrmTag = 0x01;
constexpr size_t kShortChunkMinBytes = 6;  // tag, a one-byte length, the CRC
constexpr uint8_t kCodecAv1 = 1;

std::span<const uint8_t> MetaDictionary() {
  return {reinterpret_cast<const uint8_t*>(kMetaDictionary.data()), kMetaDictionary.size()};
}

std::string Name(uint32_t type) {
  std::string s(4, '?');
  for (int i = 0; i < 4; ++i) {
    char c = static_cast<char>(type >> (8 * i));
    s[i] = (c >= 32 && c < 127) ? c : '?';
  }
  return s;
}

Status Corrupt(uint64_t offset, const std::string& what) {
  return Status(StatusCode::kCorrupt, "chunk at byte " + std::to_string(offset) + ": " + what);
}

// The short VFRM chunk at `pos` (its tag checked by the caller), as ChunkAt.
Status ShortChunkAt(std::span<const uint8_t> all, size_t pos, std::span<const uint8_t>* payload,
                    size_t* chunkBytes) {
  const std::string where = "chunk VFRM at byte " + std::to_string(pos);
  if (all.size() - pos < kShortChunkMinBytes)
    return Status(StatusCode::kNeedMoreBytes, where + ": file ends inside a chunk header");
  ByteReader ch(all.subspan(pos + 1, std::min<size_t>(5, all.size() - pos - 1)));
  const uint32_t length = ch.Varint();
  if (!ch.ok()) return Corrupt(pos, "VFRM length is no LEB128 varint");
  const size_t header = 1 + (std::min<size_t>(5, all.size() - pos - 1) - ch.remaining());
  if (length > all.size() - pos - header - 4)
    return Status(StatusCode::kNeedMoreBytes,
                  where + " claims " + std::to_string(length) + " bytes, the file ends first");
  ByteReader crc(all.subspan(pos + header + length, 4));
  if (kCheckCrc && ibr::Crc32(all.data() + pos, header + length) != crc.U32())
    return Corrupt(pos, "VFRM fails its CRC");
  *payload = all.subspan(pos + header, length);
  *chunkBytes = header + length + 4;
  return Status::Ok();
}

// The chunk at `pos`: its type and payload once its length fits the file and its CRC holds;
// with `shortFrames` (VIDC frame layout 2) also a short VFRM chunk.
Status ChunkAt(std::span<const uint8_t> all, size_t pos, bool shortFrames, uint32_t* type,
               std::span<const uint8_t>* payload, size_t* chunkBytes) {
  if (shortFrames && pos < all.size() && all[pos] == kShortVFrmTag) {
    *type = kVFrm;
    return ShortChunkAt(all, pos, payload, chunkBytes);
  }
  if (all.size() - pos < kChunkOverhead)
    return Status(StatusCode::kNeedMoreBytes,
                  "chunk at byte " + std::to_string(pos) + ": file ends inside a chunk header");
  ByteReader ch(all.subspan(pos, 8));
  *type = ch.U32();
  const uint32_t length = ch.U32();
  if (length > all.size() - pos - kChunkOverhead)
    return Status(StatusCode::kNeedMoreBytes,
                  "chunk " + Name(*type) + " at byte " + std::to_string(pos) + " claims " +
                      std::to_string(length) + " bytes, the file ends first");
  ByteReader crc(all.subspan(pos + 8 + length, 4));
  if (kCheckCrc && ibr::Crc32(all.data() + pos, 8 + length) != crc.U32())
    return Corrupt(pos, Name(*type) + " fails its CRC");
  *payload = all.subspan(pos + 8, length);
  *chunkBytes = kChunkOverhead + length;
  return Status::Ok();
}

}  // namespace

ibr::PredictionSettings ArchiveHeader::Prediction() const {
  ibr::PredictionSettings p;
  p.concavityThreshold = concavityThreshold;
  p.background = background;
  (void)ibr::SetPredictionRuleBits(predictionRules, &p);  // checked when parsed
  return p;
}

VideoStreamInfo ArchiveHeader::Video() const {
  VideoStreamInfo v;
  v.width = width, v.height = height, v.bounds = bounds;
  v.prediction = Prediction();
  // The warp predicts from anchors that carry no front plane: the header's connectivity, never
  // the front rule.
  v.prediction.frontRule = false;
  v.prediction.objectIds = false;  // anchors carry no id plane
  v.depthQuantum = depthQuantum;
  v.layout = layout;
  v.predictedReferences = predictedReferences;
  v.lossyDepth = lossyDepth;
  v.prediction.silhouetteGuard = !warpWithoutGuard;
  v.backgroundFromColour = predictedReferences && backgroundFromColour;
  v.leanFrames = leanFrames;
  v.bareUnits = shortFrames;
  return v;
}

VideoPayloadContext ArchiveHeader::FrameContext(const ibr::Camera* previous, uint32_t previousIndex,
                                                const PoseHistory& earlier) const {
  return {leanFrames, previous, previousIndex, shortFrames, shortFrames ? earlier : PoseHistory{}};
}

std::vector<uint8_t> EncodeHeaderPayload(const ArchiveHeader& h) {
  ByteWriter p;
  p.U32(static_cast<uint32_t>(h.width));
  p.U32(static_cast<uint32_t>(h.height));
  p.U8(h.background.r);
  p.U8(h.background.g);
  p.U8(h.background.b);
  p.U8(h.background.a);
  for (int i = 0; i < 3; ++i) p.F64(h.bounds.lo[i]);
  for (int i = 0; i < 3; ++i) p.F64(h.bounds.hi[i]);
  p.F64(h.concavityThreshold);
  p.F64(h.depthQuantum);
  p.U32(h.cachedIFrames);
  p.U64(h.volumeFingerprint);
  p.U64(h.transferFunctionFingerprint);
  // Absent: the paper's (what older readers expect). The video coding has no front rule.
  const uint8_t rules = h.coding == Coding::kVideo ? h.predictionRules & 1 : h.predictionRules;
  if (rules != 0) p.U8(rules);
  return std::move(p.bytes());
}

ibr::StatusOr<ArchiveHeader> ParseHeaderPayload(std::span<const uint8_t> payload) {
  ByteReader p(payload);
  ArchiveHeader h;
  const uint32_t w = p.U32(), hh = p.U32();
  h.background = {p.U8(), p.U8(), p.U8(), p.U8()};
  for (int i = 0; i < 3; ++i) h.bounds.lo[i] = p.F64();
  for (int i = 0; i < 3; ++i) h.bounds.hi[i] = p.F64();
  h.concavityThreshold = p.F64();
  h.depthQuantum = p.F64();
  h.cachedIFrames = p.U32();
  h.volumeFingerprint = p.U64();
  h.transferFunctionFingerprint = p.U64();
  if (!p.ok()) return Status(StatusCode::kCorrupt, "HEAD chunk too short");
  if (p.remaining() > 0) {
    h.predictionRules = p.U8();
    ibr::PredictionSettings check;
    if (auto s = ibr::SetPredictionRuleBits(h.predictionRules, &check); !s.ok()) return s;
  }
  if (w < 1 || hh < 1 || w > static_cast<uint32_t>(ibr::kMaxImageSide) ||
      hh > static_cast<uint32_t>(ibr::kMaxImageSide))
    return Status(StatusCode::kCorrupt, "image size out of range");
  if (!(h.concavityThreshold >= 0) || !ibr::IsValidDepthQuantum(h.depthQuantum) ||
      h.cachedIFrames < 1 || h.cachedIFrames > 1024)
    return Status(StatusCode::kCorrupt, "header values out of range");
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(h.bounds.lo[i]) || !std::isfinite(h.bounds.hi[i]))
      return Status(StatusCode::kCorrupt, "bounds not finite");
  h.width = static_cast<int>(w);
  h.height = static_cast<int>(hh);
  return h;
}

namespace {
constexpr uint8_t kWarpWithoutGuard = 1, kBackgroundFromColour = 2;  // VIDC's fifth byte
constexpr uint8_t kLeanFrameLayout = 1, kShortFrameLayout = 2;       // VIDC's sixth byte
}  // namespace

void UseLikelyWarpRules(ArchiveHeader* h) {
  h->warpWithoutGuard = true;
  h->backgroundFromColour = h->predictedReferences;
  h->concavityThreshold *= kLikelyThresholdScale;
}

std::vector<uint8_t> EncodeVideoCodingPayload(const ArchiveHeader& h) {
  ByteWriter v;
  v.U8(kCodecAv1);
  v.U8(static_cast<uint8_t>(h.layout));
  v.U8(h.predictedReferences ? 1 : 0);
  v.U8(h.lossyDepth ? 1 : 0);
  const uint8_t rules = static_cast<uint8_t>((h.warpWithoutGuard ? kWarpWithoutGuard : 0) |
                                             (h.backgroundFromColour ? kBackgroundFromColour : 0));
  if (rules || h.leanFrames) v.U8(rules);
  if (h.leanFrames) v.U8(h.shortFrames ? kShortFrameLayout : kLeanFrameLayout);
  return std::move(v.bytes());
}

Status ParseVideoCodingPayload(std::span<const uint8_t> payload, ArchiveHeader* h) {
  ByteReader p(payload);
  const uint8_t codec = p.U8(), layout = p.U8(), references = p.U8(), depth = p.U8();
  // The optional bytes: the warp rules (written when not 0 or a frame layout follows), the
  // frame layout (written when not 0).
  const uint8_t rules = p.ok() && p.remaining() >= 1 ? p.U8() : 0;
  const uint8_t frames = p.ok() && p.remaining() == 1 ? p.U8() : 0;
  constexpr uint8_t kKnownRules = kWarpWithoutGuard | kBackgroundFromColour;
  if (!p.ok() || p.remaining() != 0 || codec != kCodecAv1 || layout >= kAv1LayoutCount ||
      references > 1 || depth > 1 || (rules & ~kKnownRules) != 0 ||
      (payload.size() == 5 && rules == 0) || frames > kShortFrameLayout ||
      (payload.size() == 6 && frames == 0))
    return Status(StatusCode::kCorrupt, "video coding parameters out of range");
  h->coding = Coding::kVideo;
  h->layout = static_cast<Av1Layout>(layout);
  h->predictedReferences = references == 1;
  h->lossyDepth = depth == 1;
  h->warpWithoutGuard = rules & kWarpWithoutGuard;
  h->backgroundFromColour = rules & kBackgroundFromColour;
  h->leanFrames = frames >= kLeanFrameLayout;
  h->shortFrames = frames == kShortFrameLayout;
  return Status::Ok();
}

std::vector<uint8_t> EncodeCompressedMeta(const std::string& json, bool dictionary) {
  ByteWriter p;
  p.U32(static_cast<uint32_t>(json.size()));
  const std::span text(reinterpret_cast<const uint8_t*>(json.data()), json.size());
  p.Bytes(dictionary ? DeflateWithDictionary(text, MetaDictionary())
                     : Compress(text, Entropy::kZlib));
  return std::move(p.bytes());
}

ibr::StatusOr<std::string> ParseCompressedMeta(std::span<const uint8_t> payload) {
  ByteReader p(payload);
  const uint32_t n = p.U32();
  if (!p.ok() || n > kMaxMetaBytes) return Status(StatusCode::kCorrupt, "ZMET length out of range");
  std::vector<uint8_t> json;
  if (!InflateWithDictionary(payload.subspan(4), MetaDictionary(), n, &json).ok())
    return Status(StatusCode::kCorrupt, "ZMET does not inflate to its length");
  return std::string(json.begin(), json.end());
}

// ---- writer --------------------------------------------------------------------------------

namespace {
// "cannot write F: No space left on device": the system's reason, read from errno at once.
Status FileError(const char* what, const std::string& path) {
  const int err = errno;
  return Status(StatusCode::kIoError, std::string(what) + " " + path +
                                          (err ? std::string(": ") + std::strerror(err) : ""));
}
}  // namespace

ibr::StatusOr<std::unique_ptr<ArchiveWriter>> ArchiveWriter::Create(const std::string& path,
                                                                    const ArchiveHeader& h) {
  if (h.width < 1 || h.height < 1 || h.width > ibr::kMaxImageSide || h.height > ibr::kMaxImageSide)
    return Status(StatusCode::kInvalidArgument, "archive image size out of range");
  auto w = std::unique_ptr<ArchiveWriter>(new ArchiveWriter());
  w->file_ = std::fopen(path.c_str(), "wb");
  if (!w->file_) return FileError("cannot create", path);
  w->path_ = path;
  w->width_ = h.width;
  w->height_ = h.height;
  w->depthQuantum_ = h.depthQuantum;
  w->objectIds_ = h.coding == Coding::kPaper && h.Prediction().objectIds;
  w->coding_ = h.coding;
  w->header_ = h;
  w->header_.shortFrames = h.shortFrames && h.leanFrames;
  ByteWriter file;
  for (uint8_t b : kMagic) file.U8(b);
  file.U32(h.coding == Coding::kVideo ? kVideoArchiveVersion : kArchiveVersion);
  if (std::fwrite(file.bytes().data(), 1, file.bytes().size(), w->file_) != file.bytes().size())
    return FileError("cannot write", path);
  w->offset_ = file.bytes().size();
  IBR_RETURN_IF_ERROR(w->WriteChunk(kHead, EncodeHeaderPayload(h)));
  if (h.metaJson.size() > kMaxMetaBytes)
    return Status(StatusCode::kInvalidArgument, "archive META larger than 1 MiB");
  const std::span meta(reinterpret_cast<const uint8_t*>(h.metaJson.data()), h.metaJson.size());
  // The video coding deflates it (ZMET, since 2026-12-24; against kMetaDictionary in frame
  // layout 2, whose VIDC comes first so that readers before it refuse the file at VIDC); the
  // paper's coding keeps its bytes.
  const bool layout2 = h.coding == Coding::kVideo && w->header_.shortFrames;
  if (layout2) IBR_RETURN_IF_ERROR(w->WriteChunk(kVidc, EncodeVideoCodingPayload(h)));
  if (!meta.empty() && h.coding == Coding::kVideo)
    IBR_RETURN_IF_ERROR(w->WriteChunk(kZmet, EncodeCompressedMeta(h.metaJson, layout2)));
  else if (!meta.empty())
    IBR_RETURN_IF_ERROR(w->WriteChunk(kMeta, meta));
  if (h.coding == Coding::kVideo && !layout2)
    IBR_RETURN_IF_ERROR(w->WriteChunk(kVidc, EncodeVideoCodingPayload(h)));
  return w;
}

ArchiveWriter::~ArchiveWriter() {
  if (file_) std::fclose(file_);
}

Status ArchiveWriter::WriteChunk(uint32_t type, std::span<const uint8_t> payload) {
  if (payload.size() > 0xffffffffu) return Status(StatusCode::kTooLarge, "chunk too large");
  ByteWriter c;
  c.U32(type);
  c.U32(static_cast<uint32_t>(payload.size()));
  c.Bytes(payload);
  return WriteSealed(&c);
}

Status ArchiveWriter::WriteShortFrameChunk(std::span<const uint8_t> payload) {
  if (payload.size() > 0xffffffffu) return Status(StatusCode::kTooLarge, "chunk too large");
  ByteWriter c;
  c.U8(kShortVFrmTag);
  c.Varint(static_cast<uint32_t>(payload.size()));
  c.Bytes(payload);
  return WriteSealed(&c);
}

// The chunk's CRC-32 of everything before it appended, then the whole chunk written and flushed.
Status ArchiveWriter::WriteSealed(ByteWriter* chunk) {
  chunk->U32(ibr::Crc32(chunk->bytes().data(), chunk->bytes().size()));
  const std::vector<uint8_t>& bytes = chunk->bytes();
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size() || std::fflush(file_) != 0)
    return FileError("cannot write", path_);
  lastChunk_ = bytes.size();
  offset_ += bytes.size();
  return Status::Ok();
}

Status ArchiveWriter::AddIFrame(uint32_t frameIndex, uint32_t id, const ibr::Frame& f,
                                uint32_t checksum, int colorStep, PlaneCoding coding) {
  if (colorStep < 1 || colorStep > kMaxColorStep)
    return Status(StatusCode::kInvalidArgument, "colour step out of range");
  if (coding_ != Coding::kPaper)
    return Status(StatusCode::kInvalidArgument, "an I-frame in a video-coded archive");
  if (f.width() != width_ || f.height() != height_)
    return Status(StatusCode::kInvalidArgument, "frame size differs from the archive's");
  if (objectIds_ != !f.objectId.empty())
    return Status(StatusCode::kInvalidArgument,
                  objectIds_ ? "an I-frame without the object ids the header announces"
                             : "an I-frame with object ids the header does not announce");
  const std::vector<uint8_t> payload =
      EncodeIFramePayload(frameIndex, id, f, checksum, colorStep, coding, depthQuantum_);
  const uint64_t at = offset_;
  IBR_RETURN_IF_ERROR(WriteChunk(kIFrm, payload));
  index_.push_back({0, frameIndex, id, at});
  uncorrected_ = frameIndex;
  return Status::Ok();
}

Status ArchiveWriter::AddPredicted(uint32_t frameIndex, const ibr::References& refs,
                                   const ibr::Frame& final, std::span<const uint32_t> order,
                                   std::span<const uint8_t> samples, uint32_t checksum,
                                   ResidualCoder coder) {
  if (final.width() != width_ || final.height() != height_)
    return Status(StatusCode::kInvalidArgument, "frame size differs from the archive's");
  if (coding_ != Coding::kPaper)
    return Status(StatusCode::kInvalidArgument, "a predicted frame in a video-coded archive");
  const std::vector<uint8_t> payload =
      EncodePredictedPayload(frameIndex, refs, final, order, samples, checksum, coder);
  const uint64_t at = offset_;
  IBR_RETURN_IF_ERROR(WriteChunk(kPFrm, payload));
  index_.push_back({1, frameIndex, refs.primary, at});
  uncorrected_ = frameIndex;
  return Status::Ok();
}

Status ArchiveWriter::AddVideoFrame(const VideoFrame& f) {
  if (coding_ != Coding::kVideo)
    return Status(StatusCode::kInvalidArgument, "a video frame in an archive of the paper's coding");
  if (f.camera.width() != width_ || f.camera.height() != height_)
    return Status(StatusCode::kInvalidArgument, "frame size differs from the archive's");
  const uint64_t at = offset_;
  const std::vector<uint8_t> payload =
      EncodeVideoPayload(f, header_.FrameContext(lastCamera_ ? &*lastCamera_ : nullptr, lastIndex_,
                                                 PoseHistoryOf(earlierCameras_)));
  IBR_RETURN_IF_ERROR(header_.shortFrames ? WriteShortFrameChunk(payload)
                                          : WriteChunk(kVFrm, payload));
  if (f.key) index_.push_back({2, f.frameIndex, f.frameIndex, at});  // the seek points only
  earlierCameras_[1] = earlierCameras_[0];
  earlierCameras_[0] = lastCamera_;
  lastCamera_ = f.camera;
  lastIndex_ = f.frameIndex;
  uncorrected_ = f.frameIndex;
  return Status::Ok();
}

Status ArchiveWriter::AddCorrection(uint32_t frameIndex, const Correction& c) {
  if (uncorrected_ != frameIndex)
    return Status(StatusCode::kInvalidArgument, "a correction must follow its frame, once");
  IBR_RETURN_IF_ERROR(WriteChunk(kCorr, EncodeCorrectionPayload(frameIndex, c)));
  uncorrected_.reset();
  return Status::Ok();
}

Status ArchiveWriter::Finish() {
  ByteWriter p;
  p.U32(static_cast<uint32_t>(index_.size()));
  for (const IndexEntry& e : index_) {
    p.U8(e.type);
    p.U32(e.frameIndex);
    p.U32(e.id);
    p.U64(e.offset);
  }
  const uint64_t at = offset_;
  IBR_RETURN_IF_ERROR(WriteChunk(kIndx, p.bytes()));
  ByteWriter d;
  d.U64(at);
  IBR_RETURN_IF_ERROR(WriteChunk(kDone, d.bytes()));
  if (std::fclose(file_) != 0) {
    file_ = nullptr;
    return FileError("cannot close", path_);
  }
  file_ = nullptr;
  return Status::Ok();
}

// ---- reader --------------------------------------------------------------------------------

bool IsArchiveFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  uint8_t m[8] = {};
  in.read(reinterpret_cast<char*>(m), 8);
  return in && std::memcmp(m, kMagic, 8) == 0;
}

// What reading knows between the chunks after HEAD.
struct ArchiveReader::ChunkState {
  uint32_t version = kArchiveVersion;
  bool haveVidc = false, sawIndex = false;
  std::vector<std::pair<uint32_t, uint64_t>> index;  // (frameIndex, offset) from INDX
  std::set<uint32_t> frameIndices;                   // the paper's coding: each once
};

Status ArchiveReader::AddFrame(uint32_t type, std::span<const uint8_t> payload, uint64_t at,
                               uint64_t chunkBytes, ChunkState* s) {
  const bool video = type == kVFrm;
  if (video != s->haveVidc)
    return Corrupt(at, video ? "VFRM out of place"
                             : "a frame of the paper's coding in a video-coded archive");
  if (s->sawIndex) return Corrupt(at, "a frame after the index");
  if (frames_.size() >= kMaxArchiveFrames) return Corrupt(at, "more frames than a reader accepts");
  const VideoPayloadContext context =
      header_.FrameContext(frames_.empty() ? nullptr : &frames_.back().camera,
                           frames_.empty() ? 0 : frames_.back().frameIndex,
                           {frames_.size() < 2 ? nullptr : &frames_[frames_.size() - 2].camera,
                            frames_.size() < 3 ? nullptr : &frames_[frames_.size() - 3].camera});
  auto parsed = video ? ParseVideoFramePayload(payload, header_.width, header_.height, context)
                      : ParseFramePayload(type == kIFrm, payload, header_.width, header_.height,
                                          header_.Prediction().objectIds);
  if (!parsed.ok()) return Corrupt(at, parsed.status().message());
  StoredFrame f = std::move(parsed).value();
  if (!video && !s->frameIndices.insert(f.frameIndex).second)
    return Corrupt(at, "frame " + std::to_string(f.frameIndex) + " occurs twice");
  f.chunkOffset = at;
  f.chunkBytes = chunkBytes;
  frames_.push_back(std::move(f));
  return Status::Ok();
}

Status ArchiveReader::AddCorrection(std::span<const uint8_t> payload, uint64_t at) {
  if (frames_.empty() || frames_.back().corrected)
    return Corrupt(at, "a correction without its frame");
  StoredFrame& f = frames_.back();
  auto parsed =
      ParseCorrectionPayload(payload, static_cast<uint64_t>(header_.width) * header_.height);
  if (!parsed.ok() || parsed->frameIndex != f.frameIndex)
    return Corrupt(at, "CORR fields out of range");
  f.correction = std::move(parsed->correction);
  f.corrected = true;
  f.correctionBytes = kChunkOverhead + payload.size();
  return Status::Ok();
}

Status ArchiveReader::ReadIndex(std::span<const uint8_t> payload, uint64_t at, ChunkState* s) {
  ByteReader p(payload);
  const uint32_t n = p.U32();
  if (!p.ok() || n > kMaxArchiveFrames || static_cast<uint64_t>(n) * 17 != p.remaining())
    return Corrupt(at, "index length disagrees with its count");
  for (uint32_t i = 0; i < n; ++i) {
    p.U8();
    uint32_t fi = p.U32();
    p.U32();
    s->index.push_back({fi, p.U64()});
  }
  s->sawIndex = true;
  return Status::Ok();
}

ibr::StatusOr<std::unique_ptr<ArchiveReader>> ArchiveReader::Open(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status(StatusCode::kNotFound, "cannot open " + path);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
  return FromBytes(bytes, path);
}

ibr::StatusOr<std::unique_ptr<ArchiveReader>> ArchiveReader::FromBytes(
    std::span<const uint8_t> bytes, const std::string& path) {
  const std::span<const uint8_t> all = bytes;
  auto r = std::unique_ptr<ArchiveReader>(new ArchiveReader());
  r->fileBytes_ = bytes.size();
  if (bytes.size() < kFileHeaderBytes || std::memcmp(bytes.data(), kMagic, 8) != 0)
    return Status(StatusCode::kCorrupt, path + ": not an ibrac archive");
  ChunkState s;
  ByteReader fh(all.subspan(8, 4));
  s.version = fh.U32();
  if (s.version != kArchiveVersion && s.version != kVideoArchiveVersion)
    return Status(StatusCode::kUnsupported,
                  path + ": archive format version " + std::to_string(s.version) +
                      ", this reader reads versions 1 and 2");
  size_t pos = kFileHeaderBytes;
  bool haveHead = false;
  while (pos < bytes.size()) {
    const uint64_t at = pos;
    uint32_t type = 0;
    std::span<const uint8_t> payload;
    size_t chunkBytes = 0;
    r->damage_ = ChunkAt(all, pos, r->header_.shortFrames, &type, &payload, &chunkBytes);
    if (!r->damage_.ok()) break;
    const uint32_t length = static_cast<uint32_t>(payload.size());
    pos += chunkBytes;
    ArchiveHeader& h = r->header_;
    if (!haveHead) {
      if (type != kHead)
        return Status(StatusCode::kCorrupt, path + ": the first chunk is not HEAD");
      auto parsed = ParseHeaderPayload(payload);
      if (!parsed.ok())
        return Status(parsed.status().code(), path + ": " + parsed.status().message());
      h = std::move(parsed).value();
      haveHead = true;
    } else if (type == kVidc) {
      if (s.version != kVideoArchiveVersion || s.haveVidc || !r->frames_.empty() ||
          !ParseVideoCodingPayload(payload, &h).ok())
        return Status(StatusCode::kCorrupt, path + ": VIDC chunk out of place or out of range");
      s.haveVidc = true;
    } else if (type == kVFrm || type == kIFrm || type == kPFrm) {
      r->damage_ = r->AddFrame(type, payload, at, chunkBytes, &s);
    } else if (type == kIndx) {
      r->damage_ = r->ReadIndex(payload, at, &s);
    } else if (type == kCorr) {
      r->damage_ = r->AddCorrection(payload, at);
    } else if (type == kMeta && length > kMaxMetaBytes) {
      r->damage_ = Corrupt(at, "META chunk too large");
    } else if (type == kMeta) {
      h.metaJson.assign(reinterpret_cast<const char*>(payload.data()), payload.size());
    } else if (type == kZmet) {
      auto json = ParseCompressedMeta(payload);
      if (json.ok())
        h.metaJson = std::move(json).value();
      else
        r->damage_ = Corrupt(at, json.status().message());
    } else if (type == kDone) {
      const bool matches = s.sawIndex && pos == bytes.size() && r->IndexMatches(s.index);
      if (!matches) r->damage_ = Corrupt(at, "the index does not match the frames");
      r->complete_ = matches;
      break;
    }
    // Unknown chunk types are skipped: a later minor revision may add some (docs/format.md).
    if (!r->damage_.ok()) break;
  }
  if (!haveHead) return Status(StatusCode::kCorrupt, path + ": no readable HEAD chunk");
  if (s.version == kVideoArchiveVersion && !s.haveVidc)
    return Status(StatusCode::kCorrupt, path + ": a version 2 archive without its VIDC chunk");
  if (r->damage_.ok() && !r->complete_)
    r->damage_ = Status(StatusCode::kNeedMoreBytes,
                        "the archive has no end marker (an interrupted export?)");
  // The paper's coding may store a frame after the I-frame that follows it (two references):
  // frames are read in file order and offered in display order. The video coding's are both.
  if (s.version == kArchiveVersion)
    std::stable_sort(
        r->frames_.begin(), r->frames_.end(),
        [](const StoredFrame& a, const StoredFrame& b) { return a.frameIndex < b.frameIndex; });
  return r;
}

// Every frame in order; or, in a video-coded archive, its key frames (written so since the
// camera change; earlier version-2 files list every frame).
bool ArchiveReader::IndexMatches(
    const std::vector<std::pair<uint32_t, uint64_t>>& index) const {
  for (bool keysOnly : {false, true}) {
    if (keysOnly && header_.coding != Coding::kVideo) break;
    size_t i = 0;
    bool matches = true;
    for (const StoredFrame& f : frames_) {
      if (keysOnly && !f.video.key) continue;
      matches = matches && i < index.size() && index[i].first == f.frameIndex &&
                index[i].second == f.chunkOffset;
      ++i;
    }
    if (matches && i == index.size()) return true;
  }
  return false;
}

int ArchiveReader::FindIFrame(uint32_t id) const {
  for (size_t k = 0; k < frames_.size(); ++k)
    if (frames_[k].type == ChunkFrameType::kIFrame && frames_[k].id == id)
      return static_cast<int>(k);
  return -1;
}

ibr::StatusOr<ibr::Frame> ArchiveReader::DecodeIFrame(size_t k) const {
  return DecodeIFramePlanes(frames_[k], header_.depthQuantum);
}

}  // namespace codec
