#include "app/cli/archive_commands.h"
#include "app/output/error_line.h"
#include "app/output/file_output.h"
#include "app/pipeline/archive_export.h"
#include "ibr/stopwatch.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "codec/archive.h"
#include "codec/archive_decoder.h"
#include "ibr/image_metrics.h"
#include "volume/transfer_function.h"

namespace app {

using ibr::Clock;
using ibr::Ms;

namespace {
// The header's prediction rules as `info` prints them (docs/prediction.md).
std::string RulesName(uint8_t bits) {
  ibr::PredictionSettings p;
  if (!ibr::SetPredictionRuleBits(bits, &p).ok()) return "unknown";
  std::string name = p.connectivity == ibr::Connectivity::kSurface ? "surface" : "paper";
  return name + (p.frontRule ? " + front" : "");
}
}  // namespace

int RunEncode(const EncodeOptions& o) {
  if (o.coding == "video") return RunVideoEncode(o.scene, o.video, o.out, o.quiet);
  if (o.coding != "paper") return Fail("--coding must be paper or video");
  const std::optional<codec::ResidualCoder> coder = codec::ResidualCoderFromName(o.residualCoder);
  if (!coder) return Fail("--residual-coder must be " + codec::ResidualCoderNames());
  auto scene = PrepareScene(o.scene);
  if (!scene.ok()) return Fail(scene.status().message());
  Scene& s = *scene;
  const int w = s.path.poses[0].width, h = s.path.poses[0].height;
  const bool bar = isatty(2);
  if (!o.quiet) fmt::print("frame type  refs     residual_px  resid%     bytes      ms\n");
  auto observer = [&](const EncodeProgress& p, const ibr::EncodedFrame& enc) {
    if (!o.quiet)
      fmt::print("{:5d}  {}  {:>7}  {:11d}  {:6.2f}  {:8d}  {:6.1f}\n", p.index,
                 enc.type == ibr::FrameType::kIFrame ? 'I' : 'P', ReferenceNames(enc.references()),
                 enc.residualPixels, 100.0 * enc.residualPixels / (static_cast<double>(w) * h),
                 p.bytes, p.ms);
    if (bar) {
      int done = static_cast<int>(40 * p.done / p.count);
      std::fprintf(stderr, "\r[%s%s] %zu/%zu", std::string(done, '#').c_str(),
                   std::string(40 - done, '.').c_str(), p.done, p.count);
      if (p.done == p.count) std::fprintf(stderr, "\n");
    }
    std::fflush(stdout);
    return true;
  };
  auto sum = EncodeArchive(s, o.scene, o.out, *coder, observer);
  if (!sum.ok()) return Fail(sum.status().message());
  const double pixels = static_cast<double>(w) * h * sum->frames;
  fmt::print(
      "wrote {}: {} frames ({} predicted), {} bytes, {:.4f} bits per pixel with I-frames, "
      "{:.4f} on predicted frames alone; encoded in {:.0f} ms\n",
      o.out, sum->frames, sum->predicted, sum->bytes, 8.0 * sum->bytes / pixels,
      sum->predicted ? 8.0 * sum->residualBytes / (static_cast<double>(w) * h * sum->predicted)
                     : 0.0,
      sum->encodeMs);
  return 0;
}

// I, P (the paper's coding); K key, A anchor, W warped, V plain (the video coding).
std::string FrameTypeName(const codec::StoredFrame& f) {
  if (f.type == codec::ChunkFrameType::kIFrame) return "I";
  if (f.type == codec::ChunkFrameType::kPredicted) return "P";
  return f.video.key ? "K" : f.video.anchor ? "A" : f.video.warped ? "W" : "V";
}

int RunArchiveInfo(const std::string& archive, bool json) {
  auto reader = codec::ArchiveReader::Open(archive);
  if (!reader.ok()) return Fail(reader.status().message());
  const codec::ArchiveReader& r = **reader;
  const codec::ArchiveHeader& h = r.header();
  const double px = static_cast<double>(h.width) * h.height;
  nlohmann::json frames = nlohmann::json::array();
  for (size_t k = 0; k < r.frameCount(); ++k) {
    const codec::StoredFrame& f = r.frame(k);
    frames.push_back({{"frame", f.frameIndex},
                      {"type", FrameTypeName(f)},
                      {"reference", f.id},
                      {"references", ReferenceNames(f.references())},
                      {"residualPixels", f.residualPixels},
                      {"bytes", f.chunkBytes},
                      {"bitsPerPixel", 8.0 * f.chunkBytes / px},
                      {"checksum", fmt::format("{:08x}", f.checksum)}});
  }
  if (json) {
    nlohmann::json j = {
        {"file", archive},
        {"width", h.width},
        {"height", h.height},
        {"depthQuantum", h.depthQuantum},
        {"coding", h.coding == codec::Coding::kVideo ? "video" : "paper"},
        {"bytes", r.fileBytes()},
        {"complete", r.complete()},
        {"damage", r.complete() ? "" : r.damage().message()},
        {"predictionRules", RulesName(h.predictionRules)},
        {"volumeFingerprint", fmt::format("{:016x}", h.volumeFingerprint)},
        {"transferFunctionFingerprint", fmt::format("{:016x}", h.transferFunctionFingerprint)},
        {"frames", frames}};
    std::cout << j.dump(1) << "\n";
  } else {
    fmt::print(
        "{}: {}x{}, {} frames, {} bytes ({:.4f} bits per pixel), depth quantum {} mm, "
        "prediction rules {}, volume {:016x}, transfer function {:016x}\n",
        archive, h.width, h.height, r.frameCount(), r.fileBytes(),
        r.frameCount() ? 8.0 * r.fileBytes() / (px * r.frameCount()) : 0.0, h.depthQuantum,
        RulesName(h.predictionRules), h.volumeFingerprint, h.transferFunctionFingerprint);
    fmt::print("frame type  refs     residual_px     bytes   bits/px  checksum\n");
    for (const auto& f : frames)
      fmt::print("{:5d}  {}  {:>7}  {:11d}  {:8d}  {:8.4f}  {}\n", f["frame"].get<int>(),
                 f["type"].get<std::string>(), f["references"].get<std::string>(),
                 f["residualPixels"].get<int>(), f["bytes"].get<uint64_t>(),
                 f["bitsPerPixel"].get<double>(), f["checksum"].get<std::string>());
  }
  if (!r.complete()) return Fail(archive + ": " + r.damage().message());
  return 0;
}

int RunVerify(const std::string& archive, const std::string& volume) {
  auto reader = codec::ArchiveReader::Open(archive);
  if (!reader.ok()) return Fail(reader.status().message());
  const codec::ArchiveReader& r = **reader;
  auto scene = PrepareSceneFromMeta(volume, r.header().metaJson);
  if (!scene.ok()) return Fail(scene.status().message());
  codec::ArchiveDecoder decoder(r);
  double sum = 0, minimum = std::numeric_limits<double>::infinity();
  int finite = 0;
  fmt::print("frame type  PSNR_dB\n");
  for (size_t k = 0; k < r.frameCount(); ++k) {
    auto final = decoder.DecodeFrame(k);
    if (!final.ok()) return Fail(fmt::format("frame {}: {}", k, final.status().message()));
    ibr::Frame truth(final->camera);
    scene->caster->RenderFrame(&truth);
    double psnr = ibr::Psnr(*final, truth);
    fmt::print("{:5d}  {}  {:8.2f}\n", r.frame(k).frameIndex, FrameTypeName(r.frame(k)), psnr);
    minimum = std::min(minimum, psnr);
    if (std::isfinite(psnr)) {
      sum += psnr;
      ++finite;
    }
  }
  if (!r.complete())
    std::fprintf(stderr, "ibrac: %s: %s\n", archive.c_str(), r.damage().message().c_str());
  fmt::print(
      "PSNR against full R_M renders over {} frames: min {:.2f} dB, mean {:.2f} dB (over the "
      "{} frames that differ at all)\n",
      r.frameCount(), minimum, finite ? sum / finite : std::numeric_limits<double>::infinity(),
      finite);
  return r.complete() ? 0 : 1;
}

int RunVideoEncode(const SceneOptions& o, const VideoOptions& video, const std::string& out,
                   bool quiet) {
  auto scene = PrepareScene(o);
  if (!scene.ok()) return Fail(scene.status().message());
  Scene& s = *scene;
  const double px = static_cast<double>(s.path.poses[0].width) * s.path.poses[0].height;
  if (!quiet) fmt::print("frame type  possible%      bytes   PSNR_dB  render_ms  code_ms\n");
  auto observer = [&](size_t i, size_t, const codec::EncodedVideoFrame& e, double psnr) {
    const codec::VideoFrame& f = e.frame;
    const char type = f.key ? 'K' : f.anchor ? 'A' : f.warped ? 'W' : 'P';
    if (!quiet)
      fmt::print("{:5d}  {}  {:9.2f}  {:9d}  {:8.2f}  {:9.1f}  {:7.1f}\n", i, type,
                 100.0 * e.possibleHits / px, f.unit.size() + f.depth.size(), psnr, e.renderMs,
                 e.warpMs + e.codeMs);
    return true;
  };
  auto sum = EncodeVideoArchive(s, o, video, out, observer);
  if (!sum.ok()) return Fail(sum.status().message());
  const double pixels = px * static_cast<double>(sum->frames);
  fmt::print(
      "wrote {}: {} frames ({} warped, {} anchors), {} bytes, {:.4f} bits per pixel ({:.4f} of "
      "them depth), PSNR mean {:.2f} min {:.2f} dB; render {:.0f} ms, warp {:.0f} ms, AV1 {:.0f} "
      "ms\n",
      out, sum->frames, sum->warped, sum->anchors, sum->bytes, 8.0 * sum->bytes / pixels,
      8.0 * sum->depthBytes / pixels, sum->psnrSum / std::max<size_t>(1, sum->frames), sum->psnrMin,
      sum->renderMs, sum->warpMs, sum->codeMs);
  return 0;
}

}  // namespace app

// The header's prediction rules as `info` prints them (docs/prediction.md).
std::string RulesName(uint8_t bits) {
  ibr::PredictionSettings p;
  if (!ibr::SetPredictionRuleBits(bits, &p).ok()) return "unknown";
  std::string name = p.connectivity == ibr::Connectivity::kSurface ? "surface" : "paper";
  return name + (p.frontRule ? " + front" : "");
}
