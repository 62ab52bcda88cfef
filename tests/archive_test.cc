// The archive format v1: round trip, random access, damage of every kind (docs/format.md).
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>

#include <gtest/gtest.h>

#include "codec/archive.h"
#include "codec/archive_decoder.h"
#include "codec/camera_coder.h"
#include "codec/frame_payload.h"
#include "ibr/camera_path.h"
#include "ibr/checksum.h"
#include "ibr/encoder.h"
#include "ibr/image_metrics.h"
#include "ibr/path_encoder.h"
#include "test_util.h"
#include "volume/phantom.h"
#include "volume/ray_caster.h"
#include "volume/surface_mesh.h"
#include "volume/surface_tracer.h"

namespace {

namespace fs = std::filesystem;

struct Encoded {
  std::string path;
  std::vector<std::vector<ibr::Rgba8>> finals;
  std::vector<uint32_t> checksums;
};

// A deterministic little scene: the CT head phantom, an orbit with both frame types. With
// `both`, through ibr::PathEncoder: frames between two I-frames from both, stored after them.
Encoded EncodeArchive(const std::string& path, int frames = 8, int w = 64, int h = 48,
                      bool both = false) {
  vol::PhantomSpec spec;
  spec.kind = vol::PhantomKind::kHead;
  spec.dims = {40, 40, 40};
  spec.spacing = {5.5, 5.5, 5.5};
  static vol::Volume v = vol::MakePhantom(spec).value();
  static auto rc =
      vol::RayCaster::Create(v, vol::PresetTransferFunction("ct-skin").value(), {}).value();
  ibr::EncoderSettings es;
  es.prediction.concavityThreshold = 5.5;
  es.policy.iframeEvery = 4;
  es.policy.residualThreshold = 1.0;
  es.policy.references = both ? ibr::ReferenceChoice::kBoth : ibr::ReferenceChoice::kNewest;
  ibr::Encoder enc(*rc, rc->visibleBounds(), es);
  codec::ArchiveHeader header;
  header.width = w;
  header.height = h;
  header.background = rc->background();
  header.bounds = rc->visibleBounds();
  header.concavityThreshold = 5.5;
  header.metaJson = "{}";
  auto writer = codec::ArchiveWriter::Create(path, header).value();
  ibr::OrbitParams op;
  op.frames = frames;
  op.degrees = 40;
  std::vector<ibr::Camera> cameras;
  const ibr::CameraPath orbit = ibr::GenerateOrbit(op, v.geometry().WorldBounds(), w, h).value();
  for (const auto& pose : orbit.poses) cameras.push_back(ibr::Camera::FromPose(pose).value());
  Encoded out{path, std::vector<std::vector<ibr::Rgba8>>(cameras.size()),
              std::vector<uint32_t>(cameras.size())};
  ibr::PathEncoder encoder(enc, cameras);
  while (auto next = encoder.Next()) {
    const ibr::EncodedFrame& f = next->frame;
    const uint32_t i = next->index;
    if (f.type == ibr::FrameType::kIFrame)
      EXPECT_TRUE(writer->AddIFrame(i, f.referenceId, *f.iframe, f.checksum).ok());
    else
      EXPECT_TRUE(
          writer->AddPredicted(i, f.references(), f.finalImage, f.order, f.residual, f.checksum)
              .ok());
    out.finals[i] = f.finalImage.color;
    out.checksums[i] = f.checksum;
  }
  EXPECT_TRUE(writer->Finish().ok());
  return out;
}

std::vector<uint8_t> ReadAll(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
void WriteAll(const std::string& p, const std::vector<uint8_t>& b) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// Decodes every frame the reader lists; returns how many matched `truth`.
size_t DecodeAll(const codec::ArchiveReader& r, const Encoded& truth) {
  codec::ArchiveDecoder dec(r);
  size_t good = 0;
  for (size_t k = 0; k < r.frameCount(); ++k) {
    auto f = dec.DecodeFrame(k);
    EXPECT_TRUE(f.ok()) << k << ": " << f.status().message();
    if (f.ok() && f->color == truth.finals[r.frame(k).frameIndex]) ++good;
  }
  return good;
}

TEST(Archive, RoundTripDecodesEveryFrameBitExactly) {
  Encoded e = EncodeArchive(TestDir() + "/a.ibrac");
  auto r = codec::ArchiveReader::Open(e.path).value();
  EXPECT_TRUE(r->complete()) << r->damage().message();
  ASSERT_EQ(r->frameCount(), 8u);
  EXPECT_EQ(r->frame(0).type, codec::ChunkFrameType::kIFrame);
  EXPECT_EQ(r->frame(1).type, codec::ChunkFrameType::kPredicted);
  EXPECT_EQ(r->header().metaJson, "{}");
  EXPECT_EQ(DecodeAll(*r, e), 8u);
}

// The client's preview of a new camera (before its residual arrives): at full size, and as a
// coarse pass (R_I on every second pixel each way, enlarged), which is the full-size frame of
// the camera, each coarse pixel repeated over 2x2; odd sizes too. The coarse pass is for large
// frames only (codec::PreviewStep): at 64x48 it is 8 dB below the full preview, at 512x512 0.5.
TEST(Archive, PreviewAndItsCoarsePassShowTheNewCamera) {
  Encoded e = EncodeArchive(TestDir() + "/preview.ibrac", 8, 65, 47);
  auto r = codec::ArchiveReader::Open(e.path).value();
  codec::StreamDecoder decoder(r->header());
  EXPECT_EQ(decoder.Preview(r->frame(0).camera, 2).status().code(), ibr::StatusCode::kNotFound);
  auto shown = decoder.Decode(r->frame(0));
  ASSERT_TRUE(shown.ok());
  decoder.SetShown(*shown);  // as a client shows it
  const ibr::Camera& next = r->frame(1).camera;
  auto full = decoder.Preview(next);
  auto coarse = decoder.Preview(next, 2);
  ASSERT_TRUE(full.ok() && coarse.ok()) << coarse.status().message();
  EXPECT_EQ(coarse->camera.pose(), next.pose());
  ASSERT_EQ(coarse->PixelCount(), full->PixelCount());
  const ibr::Camera small = ibr::Camera::FromPose(ibr::CoarsePose(next, 2)).value();
  EXPECT_EQ(small.width(), 33);
  EXPECT_EQ(small.height(), 24);
  auto direct = decoder.Preview(small);
  ASSERT_TRUE(direct.ok()) << direct.status().message();
  for (int y = 0; y < next.height(); ++y)
    for (int x = 0; x < next.width(); ++x)
      ASSERT_EQ(coarse->color[y * next.width() + x], direct->color[(y / 2) * 33 + x / 2])
          << x << "," << y;
  EXPECT_NE(coarse->color, full->color);
  EXPECT_GT(ibr::Psnr(*coarse, *full), 20.0);
  auto exact = decoder.Decode(r->frame(1));
  ASSERT_TRUE(exact.ok());
  // Worth showing: closer to the new frame than the frame shown before it (its possible hits
  // take that frame's pixels where the I-frame cannot fill them).
  auto before = decoder.Decode(r->frame(0));
  ASSERT_TRUE(before.ok());
  EXPECT_GT(ibr::Psnr(*full, *exact), ibr::Psnr(*before, *exact));
  EXPECT_EQ(codec::PreviewStep(64, 48), 1);
  EXPECT_EQ(codec::PreviewStep(384, 384), 1);
  EXPECT_EQ(codec::PreviewStep(512, 512), 2);
  EXPECT_EQ(codec::PreviewStep(1024, 1024), 3);
  EXPECT_EQ(codec::PreviewStep(16384, 16384), 8);
}

TEST(Archive, AnyFrameDecodesFromItsIFrameAndResidualAlone) {
  Encoded e = EncodeArchive(TestDir() + "/a.ibrac");
  auto r = codec::ArchiveReader::Open(e.path).value();
  for (size_t k : {7u, 2u, 5u}) {
    codec::ArchiveDecoder fresh(*r);  // nothing decoded before
    auto f = fresh.DecodeFrame(k);
    ASSERT_TRUE(f.ok()) << f.status().message();
    EXPECT_EQ(f->color, e.finals[k]);
  }
}

TEST(Archive, TruncationAtEveryChunkBoundaryAndInsideChunks) {
  const std::string dir = TestDir();
  Encoded e = EncodeArchive(dir + "/a.ibrac");
  const std::vector<uint8_t> bytes = ReadAll(e.path);
  auto full = codec::ArchiveReader::Open(e.path).value();
  std::vector<uint64_t> ends;  // where each frame chunk ends
  for (size_t k = 0; k < full->frameCount(); ++k)
    ends.push_back(full->frame(k).chunkOffset + full->frame(k).chunkBytes);
  std::vector<uint64_t> cuts;
  for (uint64_t end : ends)
    for (int64_t d : {0, -1, -4, -13, -100}) cuts.push_back(static_cast<uint64_t>(end + d));
  cuts.push_back(bytes.size() - 1);   // inside DONE
  cuts.push_back(bytes.size() - 21);  // inside INDX or at its end
  for (uint64_t cut : cuts) {
    std::vector<uint8_t> t(bytes.begin(), bytes.begin() + cut);
    WriteAll(dir + "/t.ibrac", t);
    auto r = codec::ArchiveReader::Open(dir + "/t.ibrac");
    ASSERT_TRUE(r.ok()) << cut << ": " << r.status().message();
    size_t expected = 0;
    while (expected < ends.size() && ends[expected] <= cut) ++expected;
    EXPECT_EQ((*r)->frameCount(), expected) << cut;
    EXPECT_FALSE((*r)->complete()) << cut;
    EXPECT_FALSE((*r)->damage().message().empty());
    EXPECT_EQ(DecodeAll(**r, e), (*r)->frameCount()) << cut;
  }
  // Inside the file header or HEAD: no archive at all, one clear error.
  for (uint64_t cut : {0u, 5u, 11u, 20u}) {
    WriteAll(dir + "/t.ibrac", std::vector<uint8_t>(bytes.begin(), bytes.begin() + cut));
    EXPECT_FALSE(codec::ArchiveReader::Open(dir + "/t.ibrac").ok()) << cut;
  }
}

TEST(Archive, BitFlipInAChunkKeepsTheFramesBeforeIt) {
  const std::string dir = TestDir();
  Encoded e = EncodeArchive(dir + "/a.ibrac");
  const std::vector<uint8_t> bytes = ReadAll(e.path);
  auto full = codec::ArchiveReader::Open(e.path).value();
  for (size_t k = 0; k < full->frameCount(); ++k) {
    const codec::StoredFrame& f = full->frame(k);
    for (uint64_t at : {f.chunkOffset + 2, f.chunkOffset + 9, f.chunkOffset + f.chunkBytes / 2,
                        f.chunkOffset + f.chunkBytes - 1}) {
      std::vector<uint8_t> b = bytes;
      b[at] ^= 0x10;
      WriteAll(dir + "/f.ibrac", b);
      auto r = codec::ArchiveReader::Open(dir + "/f.ibrac");
      ASSERT_TRUE(r.ok());
      EXPECT_EQ((*r)->frameCount(), k) << "flip at " << at;
      EXPECT_FALSE((*r)->complete());
      EXPECT_NE((*r)->damage().message().find("byte"), std::string::npos);
      EXPECT_EQ(DecodeAll(**r, e), k);
    }
  }
}

TEST(Archive, UnknownVersionAndNotAnArchiveAreRefused) {
  const std::string dir = TestDir();
  Encoded e = EncodeArchive(dir + "/a.ibrac", 2);
  std::vector<uint8_t> b = ReadAll(e.path);
  b[8] = 3;
  WriteAll(dir + "/v3.ibrac", b);
  auto r = codec::ArchiveReader::Open(dir + "/v3.ibrac");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), ibr::StatusCode::kUnsupported);
  EXPECT_NE(r.status().message().find("version 3"), std::string::npos);
  // Version 2 is the video coding: without its VIDC chunk it is refused, not misread.
  b[8] = 2;
  WriteAll(dir + "/v2.ibrac", b);
  auto v2 = codec::ArchiveReader::Open(dir + "/v2.ibrac");
  ASSERT_FALSE(v2.ok());
  EXPECT_NE(v2.status().message().find("VIDC"), std::string::npos) << v2.status().message();
  WriteAll(dir + "/x.ibrac", {'h', 'e', 'l', 'l', 'o'});
  EXPECT_FALSE(codec::ArchiveReader::Open(dir + "/x.ibrac").ok());
  EXPECT_EQ(codec::ArchiveReader::Open(dir + "/none.ibrac").status().code(),
            ibr::StatusCode::kNotFound);
}

// Rewrites the CRC of the chunk at `at` after its payload was edited.
void FixCrc(std::vector<uint8_t>* b, size_t at) {
  uint32_t len;
  std::memcpy(&len, b->data() + at + 4, 4);
  uint32_t crc = ibr::Crc32(b->data() + at, 8 + len);
  std::memcpy(b->data() + at + 8 + len, &crc, 4);
}

TEST(Archive, OversizedLengthsAndCountsAreRefusedBeforeAllocating) {
  const std::string dir = TestDir();
  Encoded e = EncodeArchive(dir + "/a.ibrac", 3);
  const std::vector<uint8_t> bytes = ReadAll(e.path);
  auto full = codec::ArchiveReader::Open(e.path).value();
  // A chunk claiming 4 GiB.
  std::vector<uint8_t> b = bytes;
  const size_t p1 = full->frame(1).chunkOffset;
  std::memset(b.data() + p1 + 4, 0xff, 4);
  WriteAll(dir + "/big.ibrac", b);
  auto r = codec::ArchiveReader::Open(dir + "/big.ibrac").value();
  EXPECT_EQ(r->frameCount(), 1u);
  EXPECT_NE(r->damage().message().find("claims"), std::string::npos);
  // A predicted frame claiming more residual pixels than the image has, with a valid CRC.
  b = bytes;
  const size_t countAt = p1 + 8 + 4 + 4 + codec::kCameraBytes + 4 + 1;
  uint32_t huge = 64 * 48 + 1;
  std::memcpy(b.data() + countAt, &huge, 4);
  FixCrc(&b, p1);
  WriteAll(dir + "/count.ibrac", b);
  r = codec::ArchiveReader::Open(dir + "/count.ibrac").value();
  EXPECT_EQ(r->frameCount(), 1u);
  EXPECT_NE(r->damage().message().find("residual count"), std::string::npos);
  // An image size in HEAD beyond the limit.
  b = bytes;
  uint32_t wide = 1u << 20;
  std::memcpy(b.data() + 12 + 8, &wide, 4);
  FixCrc(&b, 12);
  WriteAll(dir + "/wide.ibrac", b);
  EXPECT_FALSE(codec::ArchiveReader::Open(dir + "/wide.ibrac").ok());
}

TEST(Archive, InterruptedExportReadsUpToItsLastCompleteFrame) {
  const std::string dir = TestDir();
  Encoded e = EncodeArchive(dir + "/a.ibrac", 6);
  auto full = codec::ArchiveReader::Open(e.path).value();
  // What a killed exporter leaves: every frame flushed, no INDX and DONE.
  std::vector<uint8_t> b = ReadAll(e.path);
  b.resize(full->frame(5).chunkOffset + full->frame(5).chunkBytes);
  WriteAll(dir + "/cut.ibrac", b);
  auto r = codec::ArchiveReader::Open(dir + "/cut.ibrac").value();
  EXPECT_EQ(r->frameCount(), 6u);
  EXPECT_FALSE(r->complete());
  EXPECT_NE(r->damage().message().find("interrupted"), std::string::npos);
  EXPECT_EQ(DecodeAll(*r, e), 6u);
}

TEST(Archive, GoldenFileOfVersion1DecodesToItsChecksums) {
  // One reference per frame (before two existed), and two (frames stored after their I-frames).
  for (bool both : {false, true}) {
    const std::string golden =
        IBRAC_TEST_DATA +
        std::string(both ? "/golden_v1_two_references.ibrac" : "/golden_v1.ibrac");
    // Regenerating writes only the two-reference file: the other is kept as written in 2026-12
    // (archives written before two references existed must still decode).
    if (both && std::getenv("IBRAC_REGENERATE_GOLDEN")) EncodeArchive(golden, 6, 48, 40, both);
    auto r = codec::ArchiveReader::Open(golden);
    ASSERT_TRUE(r.ok()) << r.status().message() << " (regenerate with IBRAC_REGENERATE_GOLDEN=1)";
    EXPECT_TRUE((*r)->complete());
    ASSERT_EQ((*r)->frameCount(), 6u);
    EXPECT_EQ((*r)->frame(1).secondId.has_value(), both) << golden;
    codec::ArchiveDecoder dec(**r);
    // Every final image equals the encoder's, byte for byte: its checksum is checked on decode.
    // (Re-encoding is not compared byte for byte: R_M and the path generator use libm, whose
    // last bit may differ between CPUs; the decoder side uses none.)
    for (size_t k = 0; k < 6; ++k) EXPECT_TRUE(dec.DecodeFrame(k).ok()) << golden << " " << k;
  }
}

// Surfaces (issue 17): the I-frames' object ids go through the archive exactly (HEAD rules bit
// 2); the writer refuses an I-frame whose ids disagree with what the header announces, and a
// volume-only header announces none.
TEST(Archive, ObjectIdsRoundTripAndTheHeaderMustAnnounceThem) {
  const std::string dir = TestDir();
  vol::PhantomSpec spec;
  spec.kind = vol::PhantomKind::kHead;
  spec.dims = {40, 40, 40};
  spec.spacing = {5.5, 5.5, 5.5};
  const vol::Volume v = vol::MakePhantom(spec).value();
  std::shared_ptr<const vol::SurfaceTracer> surfaces =
      vol::SurfaceTracer::Create({vol::ExtractIsosurface(v, 500).value()}).value();
  auto rc = vol::RayCaster::Create(v, vol::PresetTransferFunction("ct-bone").value(), {}, surfaces)
                .value();
  ibr::EncoderSettings es;
  es.prediction.concavityThreshold = 5.5;
  es.prediction.objectIds = true;
  ibr::Encoder enc(*rc, rc->visibleBounds(), es);
  const ibr::Camera cam = LookAt({60, -300, 40}, {0, 0, 0}, 64, 48);
  const ibr::EncodedFrame f = enc.Encode(cam);
  ASSERT_EQ(f.type, ibr::FrameType::kIFrame);
  ASSERT_EQ(f.iframe->objectId.size(), f.iframe->PixelCount());
  int onSurface = 0;
  for (uint16_t id : f.iframe->objectId) onSurface += id == 1;
  EXPECT_GT(onSurface, 50);
  codec::ArchiveHeader header;
  header.width = 64, header.height = 48;
  header.background = rc->background();
  header.bounds = rc->visibleBounds();
  header.concavityThreshold = 5.5;
  header.predictionRules = ibr::PredictionRuleBits(es.prediction);
  EXPECT_EQ(header.predictionRules & 4, 4);
  {
    auto w = codec::ArchiveWriter::Create(dir + "/ids.ibrac", header).value();
    ASSERT_TRUE(w->AddIFrame(0, f.referenceId, *f.iframe, f.checksum).ok());
    ibr::Frame noIds = *f.iframe;
    noIds.objectId.clear();
    EXPECT_FALSE(w->AddIFrame(1, 7, noIds, f.checksum).ok());  // the header announced ids
    ASSERT_TRUE(w->Finish().ok());
  }
  auto r = codec::ArchiveReader::Open(dir + "/ids.ibrac").value();
  ASSERT_EQ(r->frameCount(), 1u);
  auto back = r->DecodeIFrame(0);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->objectId, f.iframe->objectId);
  EXPECT_EQ(back->color, f.iframe->color);
  header.predictionRules = 1;  // a volume-only header: no ids may be written
  auto plain = codec::ArchiveWriter::Create(dir + "/plain.ibrac", header).value();
  EXPECT_FALSE(plain->AddIFrame(0, f.referenceId, *f.iframe, f.checksum).ok());
}

// Two references: a frame is stored after the I-frame that follows it, read in display order,
// and decodes from its two I-frames alone; a cut keeps what was stored before it.
TEST(Archive, FramesAfterTheirSecondReferenceReadInDisplayOrder) {
  const std::string dir = TestDir();
  Encoded e = EncodeArchive(dir + "/b.ibrac", 8, 64, 48, true);
  auto r = codec::ArchiveReader::Open(e.path).value();
  ASSERT_TRUE(r->complete()) << r->damage().message();
  ASSERT_EQ(r->frameCount(), 8u);
  for (size_t k = 0; k < 8; ++k) EXPECT_EQ(r->frame(k).frameIndex, k);
  EXPECT_LT(r->frame(4).chunkOffset, r->frame(1).chunkOffset);  // I4 is stored before P1
  EXPECT_EQ(r->frame(1).secondId, std::optional(r->frame(4).id));
  EXPECT_EQ(r->frame(3).id, r->frame(4).id);       // nearer to I4: it is the primary
  EXPECT_FALSE(r->frame(6).secondId.has_value());  // after the last I-frame: one reference
  EXPECT_EQ(DecodeAll(*r, e), 8u);
  for (size_t k : {3u, 1u, 6u}) {
    codec::ArchiveDecoder fresh(*r);
    auto f = fresh.DecodeFrame(k);
    ASSERT_TRUE(f.ok()) << k << ": " << f.status().message();
    EXPECT_EQ(f->color, e.finals[k]) << k;
  }
  // Cut after I4 (file order 0, 4, 1, ...): frames 0 and 4, both decodable.
  std::vector<uint8_t> b = ReadAll(e.path);
  b.resize(r->frame(4).chunkOffset + r->frame(4).chunkBytes);
  WriteAll(dir + "/cut.ibrac", b);
  auto cut = codec::ArchiveReader::Open(dir + "/cut.ibrac").value();
  ASSERT_EQ(cut->frameCount(), 2u);
  EXPECT_EQ(cut->frame(1).frameIndex, 4u);
  EXPECT_EQ(DecodeAll(*cut, e), 2u);
}

TEST(Archive, AFrameIndexTwiceOrAReferenceNamedTwiceIsDamage) {
  const std::string dir = TestDir();
  Encoded e = EncodeArchive(dir + "/a.ibrac", 2);
  auto r = codec::ArchiveReader::Open(e.path).value();
  codec::ArchiveDecoder dec(*r);
  ibr::Frame i0 = dec.DecodeFrame(0).value();
  codec::ArchiveHeader h = r->header();
  auto w = codec::ArchiveWriter::Create(dir + "/twice.ibrac", h).value();
  ASSERT_TRUE(w->AddIFrame(0, 0, i0, r->frame(0).checksum).ok());
  ASSERT_TRUE(w->AddIFrame(0, 1, i0, r->frame(0).checksum).ok());
  ASSERT_TRUE(w->Finish().ok());
  auto twice = codec::ArchiveReader::Open(dir + "/twice.ibrac").value();
  EXPECT_EQ(twice->frameCount(), 1u);
  EXPECT_NE(twice->damage().message().find("frame 0 occurs twice"), std::string::npos)
      << twice->damage().message();
  const std::vector<uint8_t> payload =
      codec::EncodePredictedPayload(1, ibr::References(0, 0u), i0, {}, {}, ibr::FrameChecksum(i0),
                                    codec::ResidualCoder::kPredictedZstd);
  auto parsed = codec::ParseFramePayload(false, payload, h.width, h.height);
  EXPECT_EQ(parsed.status().code(), ibr::StatusCode::kCorrupt);
}

// A second reference the archive does not hold: the frame fails kNotFound, others decode.
TEST(Archive, AMissingSecondReferenceFailsThatFrameOnly) {
  const std::string dir = TestDir();
  Encoded e = EncodeArchive(dir + "/a.ibrac", 2);
  auto r = codec::ArchiveReader::Open(e.path).value();
  codec::ArchiveDecoder dec(*r);
  ibr::Frame i0 = dec.DecodeFrame(0).value();
  auto w = codec::ArchiveWriter::Create(dir + "/m.ibrac", r->header()).value();
  ASSERT_TRUE(w->AddIFrame(0, 0, i0, r->frame(0).checksum).ok());
  ASSERT_TRUE(w->AddPredicted(1, ibr::References(0, 7u), i0, {}, {}, ibr::FrameChecksum(i0)).ok());
  ASSERT_TRUE(w->Finish().ok());
  auto m = codec::ArchiveReader::Open(dir + "/m.ibrac").value();
  ASSERT_TRUE(m->complete());
  codec::ArchiveDecoder md(*m);
  EXPECT_TRUE(md.DecodeFrame(0).ok());
  auto f = md.DecodeFrame(1);
  EXPECT_EQ(f.status().code(), ibr::StatusCode::kNotFound) << f.status().message();
}

TEST(Archive, IsArchiveFileReadsTheMagicOnly) {
  const std::string dir = TestDir();
  Encoded e = EncodeArchive(dir + "/a.ibrac", 2);
  EXPECT_TRUE(codec::IsArchiveFile(e.path));
  std::vector<uint8_t> b = ReadAll(e.path);
  WriteAll(dir + "/short", std::vector<uint8_t>(b.begin(), b.begin() + 7));
  EXPECT_FALSE(codec::IsArchiveFile(dir + "/short"));
  b[7] = 0;  // the DOS end-of-file byte
  WriteAll(dir + "/other", b);
  EXPECT_FALSE(codec::IsArchiveFile(dir + "/other"));
  EXPECT_FALSE(codec::IsArchiveFile(dir + "/missing"));
}

}  // namespace
