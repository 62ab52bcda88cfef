// The archive format v1: round trip, random access, damage of every kind (docs/format.md).
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>

#include "codec/archive.h"
#include "codec/archive_decoder.h"
#include "codec/camera_coder.h"
#include "ibr/camera_path.h"
#include "ibr/checksum.h"
#include "ibr/encoder.h"
#include "test_util.h"
#include "volume/phantom.h"
#include "volume/ray_caster.h"

namespace {

namespace fs = std::filesystem;

struct Encoded {
  std::string path;
  std::vector<std::vector<ibr::Rgba8>> finals;
  std::vector<uint32_t> checksums;
};

// A deterministic little scene: the CT head phantom, an orbit with both frame types.
Encoded EncodeArchive(const std::string& path, int frames = 8, int w = 64, int h = 48) {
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
  auto poses = ibr::GenerateOrbit(op, v.geometry().WorldBounds(), w, h).value().poses;
  Encoded out{path, {}, {}};
  for (size_t i = 0; i < poses.size(); ++i) {
    auto f = enc.Encode(ibr::Camera::FromPose(poses[i]).value());
    if (f.type == ibr::FrameType::kIFrame)
      EXPECT_TRUE(writer->AddIFrame(i, f.referenceId, *f.iframe, f.checksum).ok());
    else
      EXPECT_TRUE(
          writer->AddPredicted(i, f.referenceId, f.finalImage, f.order, f.residual, f.checksum)
              .ok());
    out.finals.push_back(f.finalImage.color);
    out.checksums.push_back(f.checksum);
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
  const std::string golden = IBRAC_TEST_DATA "/golden_v1.ibrac";
  if (std::getenv("IBRAC_REGENERATE_GOLDEN")) EncodeArchive(golden, 6, 48, 40);
  auto r = codec::ArchiveReader::Open(golden);
  ASSERT_TRUE(r.ok()) << r.status().message() << " (regenerate with IBRAC_REGENERATE_GOLDEN=1)";
  EXPECT_TRUE((*r)->complete());
  ASSERT_EQ((*r)->frameCount(), 6u);
  codec::ArchiveDecoder dec(**r);
  // Every final image equals the encoder's, byte for byte: its checksum is checked on decode.
  // (Re-encoding is not compared byte for byte: R_M and the path generator use libm, whose
  // last bit may differ between CPUs; the decoder side uses none.)
  for (size_t k = 0; k < 6; ++k) EXPECT_TRUE(dec.DecodeFrame(k).ok()) << k;
}

}  // namespace
