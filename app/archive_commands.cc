#include "app/archive_commands.h"
#include "app/archive_export.h"
#include "app/command_util.h"
#include "app/file_output.h"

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

namespace {
// The header's prediction rules as `info` prints them (docs/prediction.md).
std::string RulesName(uint8_t bits) {
  ibr::PredictionSettings p;
  if (!ibr::SetPredictionRuleBits(bits, &p).ok()) return "unknown";
  std::string name = p.connectivity == ibr::Connectivity::kSurface ? "surface" : "paper";
  return name + (p.frontRule ? " + front" : "");
}
}  // namespace

std::string ReferenceNames(const ibr::References& refs) {
  return refs.second ? fmt::format("{}+{}", refs.primary, *refs.second)
                     : std::to_string(refs.primary);
}

ibr::StatusOr<std::vector<ibr::Camera>> PathCameras(const Scene& s) {
  const int w = s.path.poses[0].width, h = s.path.poses[0].height;
  std::vector<ibr::Camera> cameras;
  for (const ibr::CameraPose& pose : s.path.poses) {
    auto cam = ibr::Camera::FromPose(pose);
    if (!cam.ok()) return cam.status();
    if (cam->width() != w || cam->height() != h)
      return ibr::Status(ibr::StatusCode::kInvalidArgument, "every frame must have one size");
    cameras.push_back(*cam);
  }
  return cameras;
}

ibr::StatusOr<EncodeSummary> EncodeArchive(Scene& s, const SceneOptions& options,
                                           const std::string& out, codec::ResidualCoder coder,
                                           const FrameObserver& observer) {
  auto cameras = PathCameras(s);
  if (!cameras.ok()) return cameras.status();
  codec::ArchiveHeader header = s.Header();
  header.metaJson = s.MetaJson(options);
  // Written beside the target and renamed when complete: an existing archive is never lost to
  // a failed or interrupted export; a failed one leaves nothing (app/file_output.h), a killed
  // one a .partial file that reads up to its last complete frame.
  const std::string partial = PartialName(out);
  auto writer = codec::ArchiveWriter::Create(partial, header);
  if (!writer.ok()) return writer.status();
  ibr::Encoder encoder(*s.caster, s.bounds, s.encoder);
  ibr::PathEncoder path(encoder, *cameras);
  EncodeSummary sum;
  const size_t n = cameras->size();
  std::error_code ec;
  for (;;) {
    auto t0 = Clock::now();
    std::optional<ibr::PathFrame> next = path.Next();
    if (!next) break;
    const ibr::EncodedFrame& enc = next->frame;
    std::optional<ibr::Frame> truth;
    if (s.maxError >= 0) {
      truth.emplace(enc.camera);
      s.caster->RenderFrame(&*truth);
    }
    auto exported = WriteFrame(writer->get(), next->index, enc, s.iframeStep,
                               truth ? &*truth : nullptr, s.maxError, coder);
    const double ms = Ms(t0, Clock::now());
    sum.encodeMs += ms;
    if (!exported.ok()) return Commit(out, exported.status());
    const uint64_t bytes = exported->frameBytes + exported->correctionBytes;
    ++sum.frames;
    if (enc.type == ibr::FrameType::kPredicted) {
      ++sum.predicted;
      sum.residualBytes += bytes;
      sum.residualPixels += enc.residualPixels;
    }
    if (observer && !observer({next->index, sum.frames, n, bytes, ms}, enc)) {
      sum.cancelled = true;
      break;
    }
  }
  if (auto st = (*writer)->Finish(); !st.ok()) return Commit(out, st);
  sum.bytes = (*writer)->bytesWritten();
  if (sum.frames == 0) {
    std::filesystem::remove(partial, ec);
    return sum;
  }
  if (auto st = Commit(out, ibr::Status::Ok()); !st.ok()) return st;
  return sum;
}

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
    fmt::print("{:5d}  {}  {:8.2f}\n", r.frame(k).frameIndex,
               FrameTypeName(r.frame(k)), psnr);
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

}  // namespace app

// The header's prediction rules as `info` prints them (docs/prediction.md).
std::string RulesName(uint8_t bits) {
  ibr::PredictionSettings p;
  if (!ibr::SetPredictionRuleBits(bits, &p).ok()) return "unknown";
  std::string name = p.connectivity == ibr::Connectivity::kSurface ? "surface" : "paper";
  return name + (p.frontRule ? " + front" : "");
}
