#include "app/simulate.h"
#include "app/archive_export.h"
#include "app/command_util.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "app/frame_io.h"
#include "app/plate_images.h"
#include "codec/archive.h"
#include "codec/archive_decoder.h"
#include "codec/raw_sequence.h"
#include "ibr/camera_path.h"
#include "ibr/checksum.h"
#include "ibr/decoder.h"
#include "ibr/encoder.h"
#include "ibr/image_metrics.h"
#include "volume/ray_caster.h"
#include "volume/transfer_function.h"

namespace app {
namespace {

namespace fs = std::filesystem;

}  // namespace

int RunSimulate(const SimulateOptions& o) {
  auto scene = PrepareScene(o.scene);
  if (!scene.ok()) return Fail(scene.status().message());
  const vol::RayCaster& rm = *scene->caster;
  const ibr::Box3 bounds = scene->bounds;
  const ibr::CameraPath& path = scene->path;
  const ibr::EncoderSettings& es = scene->encoder;
  const int w = path.poses[0].width, h = path.poses[0].height;
  ibr::Encoder encoder(rm, bounds, es);
  const ibr::PredictionSettings ds = scene->Prediction();
  ibr::Decoder decoder(bounds, ds, es.policy.cachedIFrames);

  if (!o.out.empty()) {
    std::error_code ec;
    fs::create_directories(o.out, ec);
    if (ec) return Fail("cannot create " + o.out + ": " + ec.message());
  }
  if (!o.quiet) {
    fmt::print(
        "{} frames {}x{} of {}, tf {}, light {}, concavity threshold {:.3g} mm, I-frame "
        "every {} or above {:.0f}% residual\n",
        path.poses.size(), w, h, o.scene.volume, o.scene.tf, o.scene.light,
        es.prediction.concavityThreshold, es.policy.iframeEvery, 100 * es.policy.residualThreshold);
    fmt::print(
        "frame type ref  residual_px  resid%  steps/px   PSNR_dB  full_ms  enc_ms (R_I + "
        "R_M)     dec_ms{}\n",
        o.archive.empty() ? "" : "     bytes");
  }
  nlohmann::json perFrame = nlohmann::json::array();
  double sumFull = 0, sumEnc = 0, sumDec = 0, sumPredict = 0, sumResidual = 0;
  double sumFullP = 0, sumEncP = 0, sumDecP = 0;
  double psnrSum = 0, psnrMin = std::numeric_limits<double>::infinity();
  int psnrCount = 0, predicted = 0;
  uint64_t residualTotal = 0, pixelsP = 0;
  std::vector<ibr::Frame> sheet;  // I-frame | extracted | residual, for a few frames
  std::shared_ptr<const ibr::Frame> currentIFrame;
  std::unique_ptr<codec::ArchiveWriter> writer;
  if (!o.archive.empty()) {
    codec::ArchiveHeader header = scene->Header(es);
    header.metaJson = scene->MetaJson(o.scene);
    auto created = codec::ArchiveWriter::Create(o.archive, header);
    if (!created.ok()) return Fail(created.status().message());
    writer = std::move(created).value();
  }
  uint64_t iframeBytes = 0, predictedBytes = 0;
  std::vector<uint32_t> checksums;
  codec::RawSequence raw;
  raw.bounds = bounds;
  raw.prediction = ds;
  for (size_t i = 0; i < path.poses.size(); ++i) {
    auto cam = ibr::Camera::FromPose(path.poses[i]);
    if (!cam.ok()) return Fail(cam.status().message());
    ibr::Frame truth(*cam);
    auto t0 = Clock::now();
    rm.RenderFrame(&truth);
    double fullMs = Ms(t0, Clock::now());
    ibr::EncodedFrame enc = encoder.Encode(*cam);
    double decMs = 0;
    const ibr::Frame* final = &enc.finalImage;
    ibr::Frame decodedStore(*cam);
    if (enc.type == ibr::FrameType::kIFrame) {
      decoder.AddIFrame(enc.referenceId, enc.iframe);
      currentIFrame = enc.iframe;
    } else {
      auto d0 = Clock::now();
      auto decoded = decoder.DecodePredicted(enc.referenceId, *cam, enc.residual, enc.checksum);
      decMs = Ms(d0, Clock::now());
      if (!decoded.ok()) return Fail(fmt::format("frame {}: {}", i, decoded.status().message()));
      if (decoded->color != enc.finalImage.color)
        return Fail(fmt::format("frame {}: decoder and encoder final images differ", i));
      decodedStore = std::move(decoded).value();
      final = &decodedStore;
    }
    double psnr = ibr::Psnr(*final, truth);
    if (!o.dump.empty()) raw.frames.push_back(codec::ToRawFrame(enc));
    checksums.push_back(enc.checksum);
    uint64_t chunkBytes = 0;
    if (writer) {
      auto w0 = Clock::now();
      auto exported = WriteFrame(writer.get(), static_cast<uint32_t>(i), enc, scene->iframeStep,
                                 &truth, scene->maxError);
      if (!exported.ok()) return Fail(exported.status().message());
      chunkBytes = exported->frameBytes + exported->correctionBytes;
      (enc.type == ibr::FrameType::kIFrame ? iframeBytes : predictedBytes) += chunkBytes;
      checksums.back() = exported->shownChecksum;
      enc.totalMs += Ms(w0, Clock::now());  // coding and writing are part of encoding
    }
    double resid = static_cast<double>(enc.residualPixels) / (static_cast<double>(w) * h);
    sumFull += fullMs;
    sumEnc += enc.totalMs;
    sumDec += enc.type == ibr::FrameType::kIFrame ? 0 : decMs;
    if (enc.type == ibr::FrameType::kPredicted) {
      ++predicted;
      sumFullP += fullMs;
      sumEncP += enc.totalMs;
      sumDecP += decMs;
      sumPredict += enc.predictMs;
      sumResidual += enc.residualMs;
      residualTotal += enc.residualPixels;
      pixelsP += static_cast<uint64_t>(w) * h;
      if (std::isfinite(psnr)) {
        psnrSum += psnr;
        ++psnrCount;
      }
      psnrMin = std::min(psnrMin, psnr);
    }
    if (!o.quiet)
      fmt::print(
          "{:5d}  {}  {:3d}  {:11d}  {:6.2f}  {:8.2f}  {:8.2f}  {:7.1f}  {:6.1f} ({:5.1f} + "
          "{:5.1f})  {:6.1f}{}\n",
          i, enc.type == ibr::FrameType::kIFrame ? 'I' : 'P', enc.referenceId, enc.residualPixels,
          100 * resid, static_cast<double>(enc.walkSteps) / (static_cast<double>(w) * h), psnr,
          fullMs, enc.totalMs, enc.predictMs, enc.residualMs, decMs,
          writer ? fmt::format("  {:8d}", chunkBytes) : std::string());
    std::fflush(stdout);
    perFrame.push_back(
        {{"frame", i},
         {"type", enc.type == ibr::FrameType::kIFrame ? "I" : "P"},
         {"reference", enc.referenceId},
         {"residualPixels", enc.residualPixels},
         {"definiteHits", enc.classPixels[0]},
         {"definiteMisses", enc.classPixels[1]},
         {"possibleHits", enc.classPixels[2]},
         {"walkSteps", enc.walkSteps},
         {"residualFraction", resid},
         {"psnr", std::isfinite(psnr) ? nlohmann::json(psnr) : nlohmann::json("inf")},
         {"fullMs", fullMs},
         {"encodeMs", enc.totalMs},
         {"predictMs", enc.predictMs},
         {"residualMs", enc.residualMs},
         {"decodeMs", decMs},
         {"checksum", enc.checksum}});
    if (!o.out.empty()) {
      std::string base = (fs::path(o.out) / fmt::format("frame_{:04d}", i)).string();
      if (auto s = WriteColorPng(*final, base + "_final.png"); !s.ok()) return Fail(s.message());
      if (enc.type == ibr::FrameType::kPredicted && sheet.size() < 12 && i % 4 == 2) {
        sheet.push_back(*currentIFrame);
        sheet.push_back(ExtractedImage(enc));
        sheet.push_back(ResidualImage(enc, rm.background()));
      }
    }
  }
  if (!o.out.empty() && !sheet.empty()) {
    // Plate 1: rows of I-frame | extracted image | residual image.
    const int rows = static_cast<int>(sheet.size() / 3);
    ibr::CameraPose pose = path.poses[0];
    pose.width = 3 * w;
    pose.height = rows * h;
    ibr::Frame contact(ibr::Camera::FromPose(pose).value());
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < 3; ++c) {
        const ibr::Frame& f = sheet[r * 3 + c];
        for (int y = 0; y < h; ++y)
          for (int xx = 0; xx < w; ++xx)
            contact.color[static_cast<size_t>(r * h + y) * 3 * w + c * w + xx] =
                f.color[static_cast<size_t>(y) * w + xx];
      }
    if (auto s = WriteColorPng(contact, (fs::path(o.out) / "plate1.png").string()); !s.ok())
      return Fail(s.message());
  }
  nlohmann::json summary = {
      {"frames", path.poses.size()},
      {"predictedFrames", predicted},
      {"meanResidualFraction", pixelsP ? static_cast<double>(residualTotal) / pixelsP : 0.0},
      {"psnrMean", psnrCount ? psnrSum / psnrCount : 0.0},
      {"psnrMin", std::isfinite(psnrMin) ? psnrMin : 0.0},
      {"encodeSpeedup", sumEnc > 0 ? sumFull / sumEnc : 0.0},
      {"decodeSpeedupPredicted", sumDecP > 0 ? sumFullP / sumDecP : 0.0},
      {"encodeSpeedupPredicted", sumEncP > 0 ? sumFullP / sumEncP : 0.0},
      {"shareRI", sumEncP > 0 ? sumPredict / sumEncP : 0.0},
      {"shareResidual", sumEncP > 0 ? sumResidual / sumEncP : 0.0}};
  fmt::print("all {} frames decoded bit-exactly ({} predicted)\n", path.poses.size(), predicted);
  fmt::print(
      "residual {:.2f}% of pixels per predicted frame; PSNR vs full render over predicted "
      "frames: mean {:.2f} dB, min {:.2f} dB\n",
      100.0 * summary["meanResidualFraction"].get<double>(), summary["psnrMean"].get<double>(),
      summary["psnrMin"].get<double>());
  const double shareRI = summary["shareRI"].get<double>(),
               shareResidual = summary["shareResidual"].get<double>();
  fmt::print(
      "speed-up over full R_M rendering: encode {:.2f}x over all frames ({:.2f}x on "
      "predicted frames: R_I {:.0f}%, residual R_M {:.0f}%{} of encode time), decode "
      "{:.2f}x on predicted frames (in memory)\n",
      summary["encodeSpeedup"].get<double>(), summary["encodeSpeedupPredicted"].get<double>(),
      100 * shareRI, 100 * shareResidual,
      o.archive.empty() ? std::string()
                        : fmt::format(", coding {:.0f}%", 100 * (1 - shareRI - shareResidual)),
      summary["decodeSpeedupPredicted"].get<double>());
  if (!o.dump.empty())
    if (auto s = codec::WriteRawSequence(raw, o.dump); !s.ok()) return Fail(s.message());
  if (writer) {
    if (auto st = writer->Finish(); !st.ok()) return Fail(st.message());
    const uint64_t total = writer->bytesWritten();
    writer.reset();
    // The client's path: the file alone, no volume, no R_M.
    auto reader = codec::ArchiveReader::Open(o.archive);
    if (!reader.ok()) return Fail(reader.status().message());
    if (!(*reader)->complete()) return Fail((*reader)->damage().message());
    codec::ArchiveDecoder adec(**reader);
    double archiveDecodeMs = 0;
    for (size_t k = 0; k < (*reader)->frameCount(); ++k) {
      auto d0 = Clock::now();
      auto frame = adec.DecodeFrame(k);
      archiveDecodeMs += Ms(d0, Clock::now());
      if (!frame.ok())
        return Fail(fmt::format("archive frame {}: {}", k, frame.status().message()));
      if (ibr::FrameChecksum(*frame) != checksums[k])
        return Fail(fmt::format("archive frame {} differs from the encoder's final image", k));
    }
    const double framePixels = static_cast<double>(w) * h;
    const double n = static_cast<double>(path.poses.size());
    fmt::print(
        "archive {}: {} bytes, {:.4f} bits per pixel with I-frames ({:.4f} residual only, "
        "per predicted frame); decoded from the file alone, every frame bit-exact, in "
        "{:.1f} ms per frame ({:.2f}x faster than full rendering)\n",
        o.archive, total, 8.0 * total / (framePixels * n),
        predicted ? 8.0 * predictedBytes / (framePixels * predicted) : 0.0, archiveDecodeMs / n,
        archiveDecodeMs > 0 ? sumFull / archiveDecodeMs : 0.0);
    summary["archiveBytes"] = total;
    summary["bitsPerPixel"] = 8.0 * total / (framePixels * n);
    summary["residualBitsPerPixel"] =
        predicted ? 8.0 * predictedBytes / (framePixels * predicted) : 0.0;
    summary["iframeBytes"] = iframeBytes;
    summary["archiveDecodeSpeedup"] = archiveDecodeMs > 0 ? sumFull / archiveDecodeMs : 0.0;
  }
  if (!o.json.empty()) {
    std::ofstream f(o.json);
    f << nlohmann::json{{"summary", summary}, {"frames", perFrame}}.dump(1) << "\n";
    if (!f) return Fail("cannot write " + o.json);
  }
  (void)sumDec;
  return 0;
}

}  // namespace app
