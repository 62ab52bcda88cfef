#include "app/eval/simulate.h"
#include "app/output/error_line.h"
#include "app/pipeline/archive_encode.h"
#include "app/pipeline/archive_export.h"
#include "ibr/stopwatch.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "app/output/png_writer.h"
#include "app/pipeline/frame_io.h"
#include "app/pipeline/plate_images.h"
#include "codec/archive.h"
#include "codec/archive_decoder.h"
#include "codec/raw_sequence.h"
#include "ibr/camera_path.h"
#include "ibr/checksum.h"
#include "ibr/decoder.h"
#include "ibr/encoder.h"
#include "ibr/image_metrics.h"
#include "ibr/path_encoder.h"
#include "volume/ray_caster.h"
#include "volume/transfer_function.h"

namespace app {

using ibr::Clock;
using ibr::Ms;
namespace {

namespace fs = std::filesystem;

// What one frame measured.
struct FrameFigures {
  bool predicted = false;
  double psnr = 0, fullMs = 0, decodeMs = 0;
  double previewPsnr = 0;  // the extracted image, possible hits filled (ibr::FillPossibleHits)
  uint64_t chunkBytes = 0;
  uint64_t lost = 0;  // visible pixels shown as background (ibr::LostToBackground)
};

// Sums over the path.
struct Totals {
  double full = 0, enc = 0, fullP = 0, encP = 0, decP = 0, predict = 0, residual = 0;
  double psnrSum = 0, psnrMin = std::numeric_limits<double>::infinity();
  double previewSum = 0, previewMin = std::numeric_limits<double>::infinity();
  int psnrCount = 0, predicted = 0;
  uint64_t residualPixels = 0, pixelsP = 0, iframeBytes = 0, predictedBytes = 0;
  uint64_t lostTotal = 0, lostMax = 0;
  uint64_t byRule[static_cast<int>(ibr::PossibleHitRule::kCount)] = {};
  void Add(const ibr::EncodedFrame& enc, const FrameFigures& f) {
    full += f.fullMs;
    enc.type == ibr::FrameType::kIFrame ? void(iframeBytes += f.chunkBytes)
                                        : void(predictedBytes += f.chunkBytes);
    this->enc += enc.totalMs;
    if (!f.predicted) return;
    ++predicted;
    fullP += f.fullMs;
    encP += enc.totalMs;
    decP += f.decodeMs;
    predict += enc.predictMs;
    residual += enc.residualMs;
    residualPixels += enc.residualPixels;
    pixelsP += enc.finalImage.PixelCount();
    lostTotal += f.lost;
    lostMax = std::max(lostMax, f.lost);
    for (int r = 0; r < static_cast<int>(ibr::PossibleHitRule::kCount); ++r)
      byRule[r] += enc.possibleByRule[r];
    if (std::isfinite(f.psnr)) {
      psnrSum += f.psnr;
      previewSum += f.previewPsnr;
      ++psnrCount;
    }
    psnrMin = std::min(psnrMin, f.psnr);
    previewMin = std::min(previewMin, f.previewPsnr);
  }
  // Each rule's share of the possible hits (docs/prediction.md).
  nlohmann::json RuleShares() const {
    nlohmann::json shares = nlohmann::json::object();
    for (int r = 1; r < static_cast<int>(ibr::PossibleHitRule::kCount); ++r)
      shares[ibr::PossibleHitRuleName(static_cast<ibr::PossibleHitRule>(r))] =
          pixelsP ? static_cast<double>(byRule[r]) / pixelsP : 0.0;
    return shares;
  }
  nlohmann::json Summary(size_t frames) const {
    return {{"frames", frames},
            {"possibleHitsByRule", RuleShares()},
            {"predictedFrames", predicted},
            {"meanResidualFraction", pixelsP ? static_cast<double>(residualPixels) / pixelsP : 0.0},
            {"psnrMean", psnrCount ? psnrSum / psnrCount : 0.0},
            {"psnrMin", std::isfinite(psnrMin) ? psnrMin : 0.0},
            {"previewPsnrMean", psnrCount ? previewSum / psnrCount : 0.0},
            {"previewPsnrMin", std::isfinite(previewMin) ? previewMin : 0.0},
            {"lostToBackgroundTotal", lostTotal},
            {"lostToBackgroundMax", lostMax},
            {"encodeSpeedup", enc > 0 ? full / enc : 0.0},
            {"decodeSpeedupPredicted", decP > 0 ? fullP / decP : 0.0},
            {"encodeSpeedupPredicted", encP > 0 ? fullP / encP : 0.0},
            {"shareRI", encP > 0 ? predict / encP : 0.0},
            {"shareResidual", encP > 0 ? residual / encP : 0.0}};
  }
};

nlohmann::json FrameJson(size_t i, const ibr::EncodedFrame& enc, const FrameFigures& f) {
  const double pixels = static_cast<double>(enc.finalImage.PixelCount());
  return {{"frame", i},
          {"type", enc.type == ibr::FrameType::kIFrame ? "I" : "P"},
          {"reference", enc.referenceId},
          {"references", ReferenceNames(enc.references())},
          {"residualPixels", enc.residualPixels},
          {"definiteHits", enc.classPixels[0]},
          {"definiteMisses", enc.classPixels[1]},
          {"possibleHits", enc.classPixels[2]},
          {"lostToBackground", f.lost},
          {"possibleByRule",
           std::vector<uint64_t>(std::begin(enc.possibleByRule) + 1, std::end(enc.possibleByRule))},
          {"walkSteps", enc.walkSteps},
          {"residualFraction", enc.residualPixels / pixels},
          {"psnr", std::isfinite(f.psnr) ? nlohmann::json(f.psnr) : nlohmann::json("inf")},
          {"previewPsnr",
           std::isfinite(f.previewPsnr) ? nlohmann::json(f.previewPsnr) : nlohmann::json("inf")},
          {"fullMs", f.fullMs},
          {"encodeMs", enc.totalMs},
          {"predictMs", enc.predictMs},
          {"residualMs", enc.residualMs},
          {"decodeMs", f.decodeMs},
          {"checksum", enc.checksum}};
}

void PrintFrame(size_t i, const ibr::EncodedFrame& enc, const FrameFigures& f, bool archive) {
  const double pixels = static_cast<double>(enc.finalImage.PixelCount());
  fmt::print(
      "{:5d}  {}  {:>7}  {:11d}  {:6.2f}  {:8.2f}  {:8.2f}  {:7.1f}  {:6.1f} ({:5.1f} + "
      "{:5.1f})  {:6.1f}  {:5d}{}\n",
      i, enc.type == ibr::FrameType::kIFrame ? 'I' : 'P', ReferenceNames(enc.references()),
      enc.residualPixels, 100 * enc.residualPixels / pixels,
      static_cast<double>(enc.walkSteps) / pixels, f.psnr, f.fullMs, enc.totalMs, enc.predictMs,
      enc.residualMs, f.decodeMs, f.lost,
      archive ? fmt::format("  {:8d}", f.chunkBytes) : std::string());
  std::fflush(stdout);
}

// Plate 1: rows of I-frame | extracted image | residual image.
ibr::Status WritePlate(const std::vector<ibr::Frame>& sheet, ibr::CameraPose pose,
                       const std::string& file) {
  const int w = pose.width, h = pose.height;
  const int rows = static_cast<int>(sheet.size() / 3);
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
  return WritePng(contact, file);
}

class SimulateRun {
 public:
  SimulateRun(const SimulateOptions& o, const Scene& scene)
      : o_(o),
        scene_(scene),
        encoder_(*scene.caster, scene.bounds, scene.encoder),
        decoder_(scene.bounds, scene.Prediction(), scene.encoder.policy.cachedIFrames) {
    raw_.bounds = scene.bounds;
    raw_.prediction = scene.Prediction();
  }
  int Run();

 private:
  ibr::Status Open();
  ibr::Status Step(ibr::PathFrame& next);
  ibr::Status Decode(const ibr::EncodedFrame& enc, ibr::Frame* decoded, FrameFigures* f,
                     ibr::ExtractedImage* extracted);
  ibr::Status Export(size_t i, ibr::EncodedFrame* enc, const ibr::Frame& truth, FrameFigures* f);
  void PrintSummary(const nlohmann::json& summary) const;
  ibr::Status CheckArchive(nlohmann::json* summary);

  const SimulateOptions& o_;
  const Scene& scene_;
  ibr::Encoder encoder_;
  ibr::Decoder decoder_;
  Totals totals_;
  nlohmann::json perFrame_ = nlohmann::json::array();
  std::vector<ibr::Frame> sheet_;  // I-frame | extracted | residual, for a few frames
  std::unique_ptr<codec::ArchiveWriter> writer_;
  std::vector<uint32_t> checksums_;  // what a decoder shows, by position in the path
  codec::RawSequence raw_;
};

ibr::Status SimulateRun::Open() {
  if (!o_.out.empty()) {
    std::error_code ec;
    fs::create_directories(o_.out, ec);
    if (ec)
      return ibr::Status(ibr::StatusCode::kIoError,
                         "cannot create " + o_.out + ": " + ec.message());
  }
  if (!o_.archive.empty()) {
    codec::ArchiveHeader header = scene_.Header(scene_.encoder);
    header.metaJson = scene_.MetaJson(o_.scene);
    auto created = codec::ArchiveWriter::Create(o_.archive, header);
    if (!created.ok()) return created.status();
    writer_ = std::move(created).value();
  }
  if (o_.quiet) return ibr::Status::Ok();
  const ibr::EncoderSettings& es = scene_.encoder;
  const ibr::CameraPose& p0 = scene_.path.poses[0];
  fmt::print(
      "{} frames {}x{} of {}, tf {}, light {}, concavity threshold {:.3g} mm, I-frame "
      "every {} or above {:.0f}% residual\n",
      scene_.path.poses.size(), p0.width, p0.height, o_.scene.volume, o_.scene.tf, o_.scene.light,
      es.prediction.concavityThreshold, es.policy.iframeEvery, 100 * es.policy.residualThreshold);
  fmt::print(
      "frame type  refs     residual_px  resid%  steps/px   PSNR_dB  full_ms  enc_ms (R_I + "
      "R_M)     dec_ms   lost{}\n",
      writer_ ? "     bytes" : "");
  return ibr::Status::Ok();
}

ibr::Status SimulateRun::Decode(const ibr::EncodedFrame& enc, ibr::Frame* decoded, FrameFigures* f,
                                ibr::ExtractedImage* extracted) {
  if (enc.type == ibr::FrameType::kIFrame) {
    decoder_.AddIFrame(enc.referenceId, enc.iframe);
    *decoded = enc.finalImage;
    return ibr::Status::Ok();
  }
  // Decoding is timed without the copy of the extracted image kept for the preview.
  auto d0 = Clock::now();
  auto prediction = decoder_.Predict(enc.references(), enc.camera);
  f->decodeMs = Ms(d0, Clock::now());
  if (!prediction.ok()) return prediction.status();
  *extracted = prediction->extracted;
  auto d1 = Clock::now();
  auto out = decoder_.Compose(std::move(prediction).value(), enc.residual, enc.checksum);
  f->decodeMs += Ms(d1, Clock::now());
  if (!out.ok()) return out.status();
  if (out->color != enc.finalImage.color)
    return ibr::Status(ibr::StatusCode::kInternal, "decoder and encoder final images differ");
  *decoded = std::move(out).value();
  return ibr::Status::Ok();
}

ibr::Status SimulateRun::Export(size_t i, ibr::EncodedFrame* enc, const ibr::Frame& truth,
                                FrameFigures* f) {
  auto w0 = Clock::now();
  auto exported = WriteFrame(writer_.get(), static_cast<uint32_t>(i), *enc, scene_.iframeStep,
                             scene_.planeCoding, &truth, scene_.maxError);
  if (!exported.ok()) return exported.status();
  f->chunkBytes = exported->frameBytes + exported->correctionBytes;
  checksums_[i] = exported->shownChecksum;
  enc->totalMs += Ms(w0, Clock::now());  // coding and writing are part of encoding
  return ibr::Status::Ok();
}

ibr::Status SimulateRun::Step(ibr::PathFrame& next) {
  const size_t i = next.index;
  ibr::EncodedFrame& enc = next.frame;
  FrameFigures f;
  ibr::Frame truth(enc.camera);
  auto t0 = Clock::now();
  scene_.caster->RenderFrame(&truth);
  f.fullMs = Ms(t0, Clock::now());
  f.predicted = enc.type == ibr::FrameType::kPredicted;
  ibr::Frame final(enc.camera);
  ibr::ExtractedImage extracted(enc.camera);
  if (auto s = Decode(enc, &final, &f, &extracted); !s.ok())
    return ibr::Status(s.code(), fmt::format("frame {}: {}", i, s.message()));
  f.psnr = ibr::Psnr(final, truth);
  if (f.predicted) {
    f.lost = ibr::LostToBackground(enc.classes, truth);
    // The preview from this frame's extraction, filled from its primary reference.
    f.previewPsnr =
        ibr::Psnr(ibr::FillPossibleHits(extracted, decoder_.FindIFrame(enc.referenceId)), truth);
  }
  if (!o_.dump.empty()) raw_.frames.push_back(codec::ToRawFrame(enc));
  checksums_[i] = enc.checksum;
  if (writer_)
    if (auto s = Export(i, &enc, truth, &f); !s.ok()) return s;
  totals_.Add(enc, f);
  if (!o_.quiet) PrintFrame(i, enc, f, writer_ != nullptr);
  perFrame_[i] = FrameJson(i, enc, f);
  if (o_.out.empty()) return ibr::Status::Ok();
  std::string base = (fs::path(o_.out) / fmt::format("frame_{:04d}", i)).string();
  if (auto s = WritePng(final, base + "_final.png"); !s.ok()) return s;
  if (f.predicted && sheet_.size() < 12 && i % 4 == 2) {
    sheet_.push_back(*decoder_.FindIFrame(enc.referenceId));  // the primary, just decoded from
    sheet_.push_back(ExtractedImage(enc));
    sheet_.push_back(ResidualImage(enc, scene_.caster->background()));
  }
  return ibr::Status::Ok();
}

void SimulateRun::PrintSummary(const nlohmann::json& s) const {
  fmt::print("all {} frames decoded bit-exactly ({} predicted)\n", scene_.path.poses.size(),
             totals_.predicted);
  fmt::print(
      "residual {:.2f}% of pixels per predicted frame; PSNR vs full render over predicted "
      "frames: mean {:.2f} dB, min {:.2f} dB (the preview before the residual: {:.2f} / {:.2f}); "
      "visible pixels lost to the background: {} in all, at most {} in a frame\n",
      100.0 * s["meanResidualFraction"].get<double>(), s["psnrMean"].get<double>(),
      s["psnrMin"].get<double>(), s["previewPsnrMean"].get<double>(),
      s["previewPsnrMin"].get<double>(), totals_.lostTotal, totals_.lostMax);
  std::string rules;
  for (const auto& [name, share] : s["possibleHitsByRule"].items())
    rules +=
        fmt::format("{}{} {:.2f}%", rules.empty() ? "" : ", ", name, 100 * share.get<double>());
  fmt::print("possible hits by rule, % of pixels per predicted frame: {}\n", rules);
  const double shareRI = s["shareRI"].get<double>(),
               shareResidual = s["shareResidual"].get<double>();
  fmt::print(
      "speed-up over full R_M rendering: encode {:.2f}x over all frames ({:.2f}x on "
      "predicted frames: R_I {:.0f}%, residual R_M {:.0f}%{} of encode time), decode "
      "{:.2f}x on predicted frames (in memory)\n",
      s["encodeSpeedup"].get<double>(), s["encodeSpeedupPredicted"].get<double>(), 100 * shareRI,
      100 * shareResidual,
      o_.archive.empty() ? std::string()
                         : fmt::format(", coding {:.0f}%", 100 * (1 - shareRI - shareResidual)),
      s["decodeSpeedupPredicted"].get<double>());
}

ibr::Status SimulateRun::CheckArchive(nlohmann::json* summary) {
  if (auto st = writer_->Finish(); !st.ok()) return st;
  const uint64_t total = writer_->bytesWritten();
  writer_.reset();
  // The client's path: the file alone, no volume, no R_M.
  auto reader = codec::ArchiveReader::Open(o_.archive);
  if (!reader.ok()) return reader.status();
  if (!(*reader)->complete()) return (*reader)->damage();
  codec::ArchiveDecoder adec(**reader);
  double decodeMs = 0;
  for (size_t k = 0; k < (*reader)->frameCount(); ++k) {
    auto d0 = Clock::now();
    auto frame = adec.DecodeFrame(k);
    decodeMs += Ms(d0, Clock::now());
    if (!frame.ok())
      return ibr::Status(ibr::StatusCode::kCorrupt,
                         fmt::format("archive frame {}: {}", k, frame.status().message()));
    if (ibr::FrameChecksum(*frame) != checksums_[k])
      return ibr::Status(ibr::StatusCode::kCorrupt,
                         fmt::format("archive frame {} differs from the encoder's final image", k));
  }
  const ibr::CameraPose& p0 = scene_.path.poses[0];
  const double framePixels = static_cast<double>(p0.width) * p0.height;
  const double n = static_cast<double>(scene_.path.poses.size());
  const int predicted = totals_.predicted;
  const double residualBpp =
      predicted ? 8.0 * totals_.predictedBytes / (framePixels * predicted) : 0.0;
  fmt::print(
      "archive {}: {} bytes, {:.4f} bits per pixel with I-frames ({:.4f} residual only, "
      "per predicted frame); decoded from the file alone, every frame bit-exact, in "
      "{:.1f} ms per frame ({:.2f}x faster than full rendering)\n",
      o_.archive, total, 8.0 * total / (framePixels * n), residualBpp, decodeMs / n,
      decodeMs > 0 ? totals_.full / decodeMs : 0.0);
  (*summary)["archiveBytes"] = total;
  (*summary)["bitsPerPixel"] = 8.0 * total / (framePixels * n);
  (*summary)["residualBitsPerPixel"] = residualBpp;
  (*summary)["iframeBytes"] = totals_.iframeBytes;
  (*summary)["archiveDecodeSpeedup"] = decodeMs > 0 ? totals_.full / decodeMs : 0.0;
  return ibr::Status::Ok();
}

int SimulateRun::Run() {
  if (auto s = Open(); !s.ok()) return Fail(s.message());
  auto cameras = PathCameras(scene_.path);
  if (!cameras.ok()) return Fail(cameras.status().message());
  checksums_.assign(cameras->size(), 0);
  perFrame_ = nlohmann::json::array();
  for (size_t i = 0; i < cameras->size(); ++i) perFrame_.push_back(nullptr);
  // The frames in encoding order (ibr::PathEncoder); printed so, reported by position.
  ibr::PathEncoder path(encoder_, std::move(cameras).value());
  while (std::optional<ibr::PathFrame> next = path.Next())
    if (auto s = Step(*next); !s.ok()) return Fail(s.message());
  if (!o_.out.empty() && !sheet_.empty())
    if (auto s =
            WritePlate(sheet_, scene_.path.poses[0], (fs::path(o_.out) / "plate1.png").string());
        !s.ok())
      return Fail(s.message());
  nlohmann::json summary = totals_.Summary(scene_.path.poses.size());
  PrintSummary(summary);
  if (!o_.dump.empty())
    if (auto s = codec::WriteRawSequence(raw_, o_.dump); !s.ok()) return Fail(s.message());
  if (writer_)
    if (auto s = CheckArchive(&summary); !s.ok()) return Fail(s.message());
  if (!o_.json.empty()) {
    std::ofstream f(o_.json);
    f << nlohmann::json{{"summary", summary}, {"frames", perFrame_}}.dump(1) << "\n";
    if (!f) return Fail("cannot write " + o_.json);
  }
  return 0;
}

}  // namespace

int RunSimulate(const SimulateOptions& o) {
  auto scene = PrepareScene(o.scene);
  if (!scene.ok()) return Fail(scene.status().message());
  SimulateRun run(o, *scene);
  return run.Run();
}

}  // namespace app
