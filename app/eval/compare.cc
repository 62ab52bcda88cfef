#include "app/eval/compare.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "app/eval/compare_video.h"
#include "app/eval/image_baselines.h"
#include "app/eval/jpegls_baseline.h"
#include "app/eval/video_baseline.h"
#include "app/output/error_line.h"
#include "app/pipeline/archive_export.h"
#include "app/pipeline/plate_images.h"
#include "codec/archive.h"
#include "codec/archive_decoder.h"
#include "codec/plane_coder.h"
#include "ibr/checksum.h"
#include "ibr/image_metrics.h"
#include "ibr/path_encoder.h"
#include "ibr/stopwatch.h"
#include "volume/transfer_function.h"

namespace app {

using ibr::Clock;
using ibr::Ms;
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// PSNR over the sequence: mean over frames that differ at all, the minimum, and the PSNR of the
// mean squared error over every frame (lossless frames count as zero error), which is what the
// rate-distortion plots use.
struct Summary {
  double mean = 0, min = std::numeric_limits<double>::infinity(), sequence = 0;
  int finite = 0;
};
Summary Summarize(const std::vector<double>& psnr) {
  Summary s;
  double sum = 0, mse = 0;
  for (double p : psnr) {
    if (std::isfinite(p)) mse += 255.0 * 255.0 / std::pow(10.0, p / 10.0);
    s.min = std::min(s.min, p);
    if (std::isfinite(p)) {
      sum += p;
      ++s.finite;
    }
  }
  s.mean = s.finite ? sum / s.finite : std::numeric_limits<double>::infinity();
  mse /= std::max<size_t>(1, psnr.size());
  s.sequence =
      mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : std::numeric_limits<double>::infinity();
  return s;
}
json Num(double v) { return std::isfinite(v) ? json(v) : json("inf"); }

struct IbracSetting {
  std::string label;
  int iframeStep = 1;
  double thresholdScale = 1.0;  // times one voxel
  int iframeEvery = 0;          // 0: the default
  int maxError = -1;            // >= 0: the error-bounded layer
  double hintMargin = -1;       // >= 0: residual rays start at the hint minus this
  double iframeThreshold = -1;  // >= 0: replaces the policy's residual threshold
  int rules = -1;       // >= 0: R_I's rules (ibr::PredictionRuleBits) instead of the scene's
  int references = -1;  // >= 0: ibr::ReferenceChoice instead of the scene's
};

ibr::StatusOr<ibr::EncoderSettings> SettingEncoder(const Scene& scene, const IbracSetting& st) {
  ibr::EncoderSettings es = scene.encoder;
  es.prediction.concavityThreshold =
      scene.encoder.prediction.concavityThreshold * st.thresholdScale;
  if (st.hintMargin >= 0) es.hintMargin = st.hintMargin;
  if (st.iframeThreshold >= 0) es.policy.residualThreshold = st.iframeThreshold;
  if (st.iframeEvery > 0) es.policy.iframeEvery = st.iframeEvery;
  if (st.references >= 0) es.policy.references = static_cast<ibr::ReferenceChoice>(st.references);
  if (st.rules >= 0)
    IBR_RETURN_IF_ERROR(ibr::SetPredictionRuleBits(static_cast<uint8_t>(st.rules), &es.prediction));
  if (st.iframeStep > 1) {
    const int step = st.iframeStep;
    es.transformIFrame = [step](ibr::Frame* f) { codec::QuantizeColor(f, step); };
  }
  return es;
}

// What encoding one setting measured, by position in the path.
struct SettingRun {
  explicit SettingRun(size_t n)
      : encMs(n), residualFraction(n), frameBytes(n), types(n), checksums(n) {}
  std::vector<double> encMs, residualFraction;
  std::vector<uint64_t> frameBytes;
  std::vector<std::string> types;
  std::vector<uint32_t> checksums;
  uint64_t total = 0, predictedBytes = 0, correctionBytes = 0, correctionAlternative = 0;
  int predicted = 0;
};

// Fig. 6: the residual image of one predicted frame, coded as images, against our stream.
json Fig6(const Scene& scene, const ibr::PathFrame& f, uint64_t bytes, const std::string& outDir) {
  ibr::Frame residualImage = ResidualImage(f.frame, scene.caster->background());
  const std::string base = (fs::path(outDir) / "fig6_residual").string();
  return {{"frame", f.index},
          {"residualPixels", f.frame.residualPixels},
          {"ibracBytes", bytes},
          {"pngBytes", ImageFileBytes(residualImage, base + ".png", "png")},
          {"jpeg75Bytes", ImageFileBytes(residualImage, base + ".jpg", "jpeg75")},
          {"gifBytes", ImageFileBytes(residualImage, base + ".gif", "gif")}};
}

// Encodes the truth frames' cameras into `file` (ibr::PathEncoder, as `ibrac encode`).
ibr::StatusOr<SettingRun> EncodeSetting(const Scene& scene, const std::vector<ibr::Frame>& truth,
                                        const IbracSetting& st, const std::string& file,
                                        const std::string& outDir, json* fig6) {
  auto es = SettingEncoder(scene, st);
  if (!es.ok()) return es.status();
  auto writer = codec::ArchiveWriter::Create(file, scene.Header(*es));
  if (!writer.ok()) return writer.status();
  ibr::Encoder encoder(*scene.caster, scene.bounds, *es);
  std::vector<ibr::Camera> cameras;
  for (const ibr::Frame& t : truth) cameras.push_back(t.camera);
  ibr::PathEncoder path(encoder, std::move(cameras));
  SettingRun run(truth.size());
  const double pixels = static_cast<double>(truth[0].PixelCount());
  bool fig6Done = fig6 == nullptr;
  for (;;) {
    auto t0 = Clock::now();
    std::optional<ibr::PathFrame> next = path.Next();
    if (!next) break;
    const size_t i = next->index;
    const ibr::EncodedFrame& enc = next->frame;
    auto exported = WriteFrame(writer->get(), next->index, enc, st.iframeStep, scene.planeCoding,
                               &truth[i], st.maxError);
    if (!exported.ok()) return exported.status();
    run.encMs[i] = Ms(t0, Clock::now());
    run.frameBytes[i] = exported->frameBytes + exported->correctionBytes;
    run.correctionBytes += exported->correctionBytes;
    run.correctionAlternative +=
        exported->correctionBytes ? exported->correctionAlternativeBytes : 0;
    run.types[i] = enc.type == ibr::FrameType::kIFrame ? "I" : "P";
    run.checksums[i] = exported->shownChecksum;
    run.residualFraction[i] = static_cast<double>(enc.residualPixels) / pixels;
    if (enc.type != ibr::FrameType::kPredicted) continue;
    ++run.predicted;
    run.predictedBytes += run.frameBytes[i];
    if (!fig6Done && i >= truth.size() / 3) {
      fig6Done = true;
      *fig6 = Fig6(scene, *next, run.frameBytes[i], outDir);
    }
  }
  IBR_RETURN_IF_ERROR((*writer)->Finish());
  run.total = (*writer)->bytesWritten();
  return run;
}

// Decodes `file` alone (C of Fig. 9): bit-exactness and the error bound checked, not assumed.
ibr::Status DecodeSetting(const std::string& file, const std::vector<ibr::Frame>& truth,
                          const IbracSetting& st, const SettingRun& run, std::vector<double>* decMs,
                          std::vector<double>* psnr) {
  auto reader = codec::ArchiveReader::Open(file);
  if (!reader.ok()) return reader.status();
  if ((*reader)->frameCount() != truth.size())
    return ibr::Status(ibr::StatusCode::kInternal, st.label + ": frames missing");
  codec::ArchiveDecoder dec(**reader);
  for (size_t k = 0; k < truth.size(); ++k) {
    auto t0 = Clock::now();
    auto frame = dec.DecodeFrame(k);
    decMs->push_back(Ms(t0, Clock::now()));
    if (!frame.ok()) return frame.status();
    if (ibr::FrameChecksum(*frame) != run.checksums[k])
      return ibr::Status(ibr::StatusCode::kInternal, st.label + ": not bit-exact");
    psnr->push_back(ibr::Psnr(*frame, truth[k]));
    if (st.maxError < 0) continue;
    int worst = 0;  // the guarantee, checked on what the client shows
    for (size_t p = 0; p < frame->PixelCount(); ++p) {
      const ibr::Rgba8 a = frame->color[p], b = truth[k].color[p];
      worst = std::max({worst, std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
    }
    if (worst > st.maxError)
      return ibr::Status(
          ibr::StatusCode::kInternal,
          fmt::format("{}: frame {} is {} from the full render", st.label, k, worst));
  }
  return ibr::Status::Ok();
}

// One ibrac setting through the archive and back: bytes, PSNR against `truth`, speed against
// `fullTotal` ms of full rendering.
ibr::StatusOr<json> RunIbracSetting(const Scene& scene, const std::vector<ibr::Frame>& truth,
                                    double fullTotal, const IbracSetting& st,
                                    const std::string& outDir, bool quiet, json* perFrame,
                                    json* fig6) {
  const size_t n = truth.size();
  const int w = truth[0].width(), h = truth[0].height();
  const double pixels = static_cast<double>(w) * h * n;
  const std::string file =
      (fs::path(outDir) / (st.label == "ibrac" ? "ibrac.ibrac" : "setting.ibrac")).string();
  auto encoded = EncodeSetting(scene, truth, st, file, outDir, fig6);
  if (!encoded.ok()) return encoded.status();
  const SettingRun& run = *encoded;
  const uint64_t total = run.total;
  const int predicted = run.predicted;
  const uint64_t predictedBytes = run.predictedBytes;
  std::vector<double> decMs, psnr;
  IBR_RETURN_IF_ERROR(DecodeSetting(file, truth, st, run, &decMs, &psnr));
  const std::vector<double>& encMs = run.encMs;
  double encTotal = 0, decTotal = 0;
  for (size_t k = 0; k < n; ++k) {
    encTotal += encMs[k];
    decTotal += decMs[k];
  }
  Summary sum = Summarize(psnr);
  json method = {
      {"method", st.label},
      {"family", "ibrac"},
      {"bytes", total},
      {"bitsPerPixel", 8.0 * total / pixels},
      {"residualBitsPerPixel",
       predicted ? 8.0 * predictedBytes / (static_cast<double>(w) * h * predicted) : 0.0},
      {"psnrMean", Num(sum.mean)},
      {"psnrMin", Num(sum.min)},
      {"psnrSequence", Num(sum.sequence)},
      {"encodeMs", encTotal},
      {"encodeSpeedup", fullTotal / encTotal},
      {"decodeSpeedup", fullTotal / decTotal},
      {"bitExact", true},
      {"correctionBytes", run.correctionBytes},
      {"correctionOtherCodingBytes", run.correctionAlternative}};
  if (perFrame) {
    json psnrJson = json::array();
    for (double p : psnr) psnrJson.push_back(Num(p));
    *perFrame = {
        {"type", run.types}, {"bytes", run.frameBytes}, {"residualFraction", run.residualFraction},
        {"psnr", psnrJson},  {"encodeMs", encMs},       {"decodeMs", decMs}};
  }
  if (!quiet)
    fmt::print(
        "{:32s} {:10d} bytes {:8.4f} bpp  PSNR seq {:6.2f} mean {:6.2f} min {:6.2f}  encode "
        "{:.2f}x decode {:.2f}x\n",
        st.label, total, 8.0 * total / pixels, sum.sequence, sum.mean, sum.min,
        fullTotal / encTotal, fullTotal / decTotal);
  std::fflush(stdout);
  return method;
}

}  // namespace

// Renders every frame of the scene's path fully with R_M: the ground truth and the baseline time.
namespace {

struct CodecRun {
  std::string encoder, label;
  std::map<std::string, std::string> options;
};

// Every run of a video codec the options ask for, in order: a label, libavcodec's encoder and
// its private options, one run per CRF.
std::vector<CodecRun> CodecRuns(const CompareOptions& o) {
  std::vector<CodecRun> runs;
  auto wanted = [&](const char* name) {
    return std::find(o.codecs.begin(), o.codecs.end(), name) != o.codecs.end();
  };
  auto add = [&](const char* name, const std::vector<int>& crfs, const char* encoder,
                 const char* label, std::map<std::string, std::string> options) {
    if (!wanted(name)) return;
    for (int crf : crfs) {
      options["crf"] = std::to_string(crf);
      runs.push_back({encoder, fmt::format(fmt::runtime(label), crf), options});
    }
  };
  if (wanted("mpeg1")) runs.push_back({"mpeg1video", "MPEG-1 (default settings)", {}});
  add("x264", o.x264Crf, "libx264", "H.264 x264 veryslow crf {}", {{"preset", "veryslow"}});
  add("x265", o.x265Crf, "libx265", "HEVC x265 slow crf {}",
      {{"preset", "slow"}, {"x265-params", "log-level=error"}});
  add("x264-rgb", o.rgbCrf, "libx264rgb", "H.264 x264 RGB veryslow crf {}",
      {{"preset", "veryslow"}, {"pix_fmt", "rgb24"}});
  add("x265-rgb", o.rgbCrf, "libx265", "HEVC x265 GBR slow crf {}",
      {{"preset", "slow"}, {"pix_fmt", "gbrp"}, {"x265-params", "log-level=error"}});
  add("x264-zerolatency", o.x264ZerolatencyCrf, "libx264", "H.264 x264 zerolatency crf {}",
      {{"preset", "medium"}, {"tune", "zerolatency"}});
  add("av1", o.av1Crf, "libaom-av1", "AV1 libaom good cpu-used 4 crf {}",
      {{"cpu-used", "4"}, {"b", "0"}});
  add("av1-lowdelay", o.av1Crf, "libaom-av1", "AV1 libaom low delay cpu-used 4 crf {}",
      {{"cpu-used", "4"}, {"b", "0"}, {"lag-in-frames", "0"}});
  // 4:4:4, as ibrac's video coding codes it (YUV 4:2:0 alone caps RGB PSNR near 45.6 dB).
  add("av1-444", o.av1Crf, "libaom-av1", "AV1 libaom 4:4:4 good cpu-used 4 crf {}",
      {{"cpu-used", "4"}, {"b", "0"}, {"pix_fmt", "yuv444p"}});
  // The same with libaom's screen-content tools (palette, intra block copy, integer motion),
  // which rendered frames gain from (docs/evaluation.md: measured, not adopted).
  add("av1-444-screen", o.av1Crf, "libaom-av1",
      "AV1 libaom 4:4:4 good cpu-used 4 screen content crf {}",
      {{"cpu-used", "4"},
       {"b", "0"},
       {"pix_fmt", "yuv444p"},
       {"aom-params", "tune-content=screen"}});
  add("svt-av1", o.svtCrf, "libsvtav1", "AV1 SVT-AV1 preset 8 crf {}", {{"preset", "8"}});
  // The low-delay streaming baselines (a server's frames as they come): libaom's real-time
  // usage at its fastest speed through FFmpeg, 4:4:4; SVT-AV1's low-delay prediction structure.
  add("av1-realtime", o.av1Crf, "libaom-av1", "AV1 libaom 4:4:4 realtime cpu-used 8 crf {}",
      {{"usage", "realtime"},
       {"cpu-used", "8"},
       {"b", "0"},
       {"lag-in-frames", "0"},
       {"pix_fmt", "yuv444p"}});
  add("svt-av1-lowdelay", o.svtCrf, "libsvtav1", "AV1 SVT-AV1 low delay preset 8 crf {}",
      {{"preset", "8"}, {"svtav1-params", "pred-struct=1"}});
  return runs;
}

// One codec run on the ground truth as a row of results.json.
ibr::StatusOr<json> CodecRow(const std::vector<ibr::Frame>& truth, const CodecRun& v, bool quiet) {
  const size_t n = truth.size();
  const double pixels = static_cast<double>(truth[0].PixelCount()) * n;
  auto run = RunVideoCodec(truth, v.encoder, v.options, v.label);
  if (!run.ok()) return run.status();
  if (run->decodedFrames != n)
    return ibr::Status(ibr::StatusCode::kInternal, "decoded " + std::to_string(run->decodedFrames) +
                                                       " frames of " + std::to_string(n));
  Summary sum = Summarize(run->psnr);
  if (!quiet)
    fmt::print(
        "{:32s} {:10d} bytes {:8.4f} bpp  PSNR seq {:6.2f} mean {:6.2f} min {:6.2f}  encode "
        "{:.0f} ms\n",
        v.label, run->bytes, 8.0 * run->bytes / pixels, sum.sequence, sum.mean, sum.min,
        run->encodeMs);
  std::fflush(stdout);
  return json{{"method", v.label},
              {"family", v.encoder},
              {"bytes", run->bytes},
              {"bitsPerPixel", 8.0 * run->bytes / pixels},
              {"psnrMean", Num(sum.mean)},
              {"psnrMin", Num(sum.min)},
              {"psnrSequence", Num(sum.sequence)},
              {"maxError", run->maxError},
              {"encodeMs", run->encodeMs},
              {"encodeSpeedup", 0.0},
              {"decodedFrames", run->decodedFrames}};
}

// The JPEG-LS intra baseline at one NEAR as a row, with the largest error it made.
ibr::StatusOr<json> JpegLsRow(const std::vector<ibr::Frame>& truth, int nearLossless, bool quiet) {
  int maxError = 0;
  auto run = RunJpegLs(truth, nearLossless, &maxError);
  if (!run.ok()) return run.status();
  const double pixels = static_cast<double>(truth[0].PixelCount()) * truth.size();
  Summary sum = Summarize(run->psnr);
  if (!quiet)
    fmt::print(
        "{:32s} {:10d} bytes {:8.4f} bpp  PSNR seq {:6.2f} mean {:6.2f} min {:6.2f}  max "
        "error {}\n",
        run->label, run->bytes, 8.0 * run->bytes / pixels, sum.sequence, sum.mean, sum.min,
        maxError);
  return json{{"method", run->label},
              {"family", "jpeg-ls"},
              {"bytes", run->bytes},
              {"bitsPerPixel", 8.0 * run->bytes / pixels},
              {"psnrMean", Num(sum.mean)},
              {"psnrMin", Num(sum.min)},
              {"psnrSequence", Num(sum.sequence)},
              {"encodeMs", run->encodeMs},
              {"encodeSpeedup", 0.0},
              {"decodedFrames", run->decodedFrames},
              {"maxError", maxError},
              {"near", nearLossless}};
}

// results.json and results.md: every method's row and the paper's Fig. 6 sizes.
void WriteResults(const json& results, const std::string& out) {
  std::ofstream js(fs::path(out) / "results.json");
  js << results.dump(1) << "\n";
  std::ofstream md(fs::path(out) / "results.md");
  double fullTotal = 0;
  for (double m : results["fullRenderMs"]) fullTotal += m;
  const size_t n = results["frames"].get<size_t>();
  md << fmt::format(
      "{} frames of `{}` at {}x{}; ground truth: full R_M renders ({:.1f} ms per frame).\n\n", n,
      results["volume"].get<std::string>(), results["width"].get<int>(),
      results["height"].get<int>(), fullTotal / n);
  md << "| method | bytes | bits/pixel | PSNR of the sequence dB | PSNR mean (frames that differ) "
        "dB | PSNR min dB | encode ms | notes |\n|---|---|---|---|---|---|---|---|\n";
  for (const json& m : results["methods"]) {
    auto num = [](const json& v) {
      return v.is_string() ? std::string("inf") : fmt::format("{:.2f}", v.get<double>());
    };
    std::string notes;
    if (m["family"] == "ibrac")
      notes = fmt::format(
          "residual only {:.4f} bpp; encode {:.2f}x, decode {:.2f}x full rendering; bit-exact",
          m["residualBitsPerPixel"].get<double>(), m["encodeSpeedup"].get<double>(),
          m["decodeSpeedup"].get<double>());
    md << fmt::format("| {} | {} | {:.4f} | {} | {} | {} | {:.0f} | {} |\n",
                      m["method"].get<std::string>(), m["bytes"].get<uint64_t>(),
                      m["bitsPerPixel"].get<double>(), num(m["psnrSequence"]), num(m["psnrMean"]),
                      num(m["psnrMin"]), m["encodeMs"].get<double>(), notes);
  }
  if (results.contains("fig6")) {
    const json& f = results["fig6"];
    md << fmt::format(
        "\nFig. 6 (frame {}, {} residual pixels): the residual image as PNG {} bytes, JPEG q75 {} "
        "bytes, "
        "GIF {} bytes; our residual chunk {} bytes.\n",
        f["frame"].get<int>(), f["residualPixels"].get<int>(), f["pngBytes"].get<uint64_t>(),
        f["jpeg75Bytes"].get<uint64_t>(), f["gifBytes"].get<uint64_t>(),
        f["ibracBytes"].get<uint64_t>());
  }
}

// The rows of ibrac's video coding (each variant asked for), then the other codecs', on `truth`.
ibr::Status AddCodingRows(Scene& scene, const CompareOptions& o,
                          const std::vector<ibr::Frame>& truth, double fullTotal, json* methods) {
  auto wanted = [&](const char* name) {
    return std::find(o.codecs.begin(), o.codecs.end(), name) != o.codecs.end();
  };
  for (const char* variant : {"video", "video-lowdelay", "video-stream", "video-nowarp",
                              "video-exact", "video-final-image"})
    if (wanted(variant))
      IBR_RETURN_IF_ERROR(AddVideoRows(scene, o.scene, truth, fullTotal, o.videoQuality, variant,
                                       o.out, o.quiet, methods));
  if (wanted("video-error-bound"))
    IBR_RETURN_IF_ERROR(AddErrorBoundVideoRows(scene, o.scene, truth, fullTotal, o.jpeglsNear,
                                               o.out, o.quiet, methods));
  for (const CodecRun& v : CodecRuns(o)) {
    auto row = CodecRow(truth, v, o.quiet);
    if (!row.ok()) return ibr::Status(row.status().code(), v.label + ": " + row.status().message());
    methods->push_back(*row);
  }
  if (wanted("jpeg-ls"))
    for (int nearLossless : o.jpeglsNear) {
      auto row = JpegLsRow(truth, nearLossless, o.quiet);
      if (!row.ok()) return row.status();
      methods->push_back(*row);
    }
  return ibr::Status::Ok();
}

}  // namespace

int RunCompare(const CompareOptions& o) {
  auto prepared = PrepareScene(o.scene);
  if (!prepared.ok()) return Fail(prepared.status().message());
  Scene& scene = *prepared;
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) return Fail("cannot create " + o.out + ": " + ec.message());
  const int w = scene.path.poses[0].width, h = scene.path.poses[0].height;
  const size_t n = scene.path.poses.size();

  // Ground truth: every frame rendered fully by R_M (A of the paper's Fig. 9).
  std::vector<ibr::Frame> truth;
  std::vector<double> fullMs;
  if (auto st = RenderPath(scene, &truth, &fullMs); !st.ok()) return Fail(st.message());
  double fullTotal = 0;
  for (double m : fullMs) fullTotal += m;
  if (!o.quiet)
    fmt::print("ground truth: {} frames {}x{}, {:.1f} ms per frame with R_M\n", n, w, h,
               fullTotal / n);

  std::fflush(stdout);
  json results = {{"volume", o.scene.volume},
                  {"frames", n},
                  {"width", w},
                  {"height", h},
                  {"fullRenderMs", fullMs}};
  json methods = json::array();

  // ---- ibrac at several settings, through the archive and back ----------------------------
  std::vector<IbracSetting> settings = {{"ibrac", 1, 1.0, 0},
                                        {"ibrac lossy I-frame step 4", 4, 1.0, 0},
                                        {"ibrac lossy I-frame step 8", 8, 1.0, 0},
                                        {"ibrac threshold 2 voxels", 1, 2.0, 0},
                                        {"ibrac I-frame every 24", 1, 1.0, 24},
                                        {"ibrac max error 0 (exact)", 1, 1.0, 0, 0},
                                        {"ibrac max error 4", DefaultIFrameStep(4), 1.0, 0, 4},
                                        {"ibrac max error 8", DefaultIFrameStep(8), 1.0, 0, 8},
                                        {"ibrac max error 16", DefaultIFrameStep(16), 1.0, 0, 16}};
  json perFrame;  // of the default setting, for Fig. 9 and the sparsity plot
  json fig6;
  if (o.defaultSettingOnly) settings.resize(1);
  if (o.errorBoundOnly)
    std::erase_if(settings, [](const IbracSetting& st) { return st.maxError < 0; });
  for (const IbracSetting& st : settings) {
    const bool main = st.label == "ibrac";
    auto method = RunIbracSetting(scene, truth, fullTotal, st, o.out, o.quiet,
                                  main ? &perFrame : nullptr, main ? &fig6 : nullptr);
    if (!method.ok()) return Fail(method.status().message());
    methods.push_back(*method);
  }
  fs::remove(fs::path(o.out) / "setting.ibrac", ec);
  results["perFrame"] = perFrame;
  if (!fig6.is_null()) results["fig6"] = fig6;

  // ---- ibrac's video coding, then the video codecs, on the same frames ------------------
  if (auto st = AddCodingRows(scene, o, truth, fullTotal, &methods); !st.ok())
    return Fail(st.message());
  results["methods"] = methods;

  WriteResults(results, o.out);
  fmt::print("wrote {}/results.json and results.md\n", o.out);
  return 0;
}

namespace {

// The encoder's knobs for `sweep`, as "knob|value" and the setting.
std::vector<std::pair<std::string, IbracSetting>> EncoderKnobs() {
  auto setting = [](std::string label, auto edit) {
    IbracSetting st{std::move(label)};
    edit(st);
    return st;
  };
  std::vector<std::pair<std::string, IbracSetting>> encoderKnobs;
  for (double t : {0.5, 1.0, 2.0, 4.0})
    encoderKnobs.push_back({fmt::format("concavity threshold|{} voxel", t),
                            setting(fmt::format("threshold {} voxels", t),
                                    [&](IbracSetting& s) { s.thresholdScale = t; })});
  for (int every : {3, 6, 12, 24})
    encoderKnobs.push_back({fmt::format("I-frame every|{}", every),
                            setting(fmt::format("I-frame every {}", every), [&](IbracSetting& s) {
                              s.iframeEvery = every;
                              s.iframeThreshold = 1.0;
                            })});
  for (double f : {0.1, 0.25, 0.5})
    encoderKnobs.push_back({fmt::format("I-frame threshold|{}", f),
                            setting(fmt::format("I-frame threshold {}", f), [&](IbracSetting& s) {
                              s.iframeEvery = 1000000;
                              s.iframeThreshold = f;
                            })});
  for (double m : {-1.0, 0.0, 3.0})
    encoderKnobs.push_back({m < 0 ? std::string("hint|exact") : fmt::format("hint|margin {} mm", m),
                            setting(m < 0 ? "exact residual" : fmt::format("hint margin {}", m),
                                    [&](IbracSetting& s) { s.hintMargin = m; })});
  for (int rules : {0, 1, 2, 3})  // paper, surface, front, both (docs/prediction.md)
    encoderKnobs.push_back(
        {fmt::format("prediction rules|{}",
                     std::array{"paper", "surface", "front", "surface + front"}[rules]),
         setting(fmt::format("rules {}", rules), [&](IbracSetting& s) { s.rules = rules; })});
  for (int refs : {0, 1})  // ibr::ReferenceChoice
    encoderKnobs.push_back({fmt::format("references|{}", refs ? "both" : "newest"),
                            setting(fmt::format("references {}", refs ? "both" : "newest"),
                                    [&](IbracSetting& s) { s.references = refs; })});
  return encoderKnobs;
}

// sweep.json and sweep.md in `o.out`.
void WriteSweep(const SweepOptions& o, const json& points) {
  std::ofstream js(fs::path(o.out) / "sweep.json");
  js << json{{"volume", o.scene.volume}, {"frames", o.scene.frames}, {"points", points}}.dump(1)
     << "\n";
  std::ofstream md(fs::path(o.out) / "sweep.md");
  md << "| knob | value | bits/pixel | PSNR sequence dB | PSNR min dB | encode speed-up | decode "
        "speed-up |\n|---|---|---|---|---|---|---|\n";
  for (const json& p : points) {
    auto num = [](const json& v) {
      return v.is_string() ? std::string("inf") : fmt::format("{:.2f}", v.get<double>());
    };
    md << fmt::format("| {} | {} | {:.4f} | {} | {} | {:.2f}x | {:.2f}x |\n",
                      p["knob"].get<std::string>(), p["value"].get<std::string>(),
                      p["bitsPerPixel"].get<double>(), num(p["psnrSequence"]), num(p["psnrMin"]),
                      p["encodeSpeedup"].get<double>(), p["decodeSpeedup"].get<double>());
  }
}

}  // namespace

int RunSweep(const SweepOptions& o) {
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec) return Fail("cannot create " + o.out + ": " + ec.message());
  json points = json::array();
  // One scene (and ground truth) per R_M setting; the encoder's knobs share it.
  auto runScene = [&](const std::string& knob, const std::string& value, SceneOptions so,
                      std::vector<std::pair<std::string, IbracSetting>> settings) -> ibr::Status {
    auto scene = PrepareScene(so);
    if (!scene.ok()) return scene.status();
    std::vector<ibr::Frame> truth;
    std::vector<double> fullMs;
    IBR_RETURN_IF_ERROR(RenderPath(*scene, &truth, &fullMs));
    double fullTotal = 0;
    for (double m : fullMs) fullTotal += m;
    if (settings.empty()) settings.push_back({value, IbracSetting{knob + " " + value}});
    for (auto& [v, st] : settings) {
      auto m = RunIbracSetting(*scene, truth, fullTotal, st, o.out, o.quiet, nullptr, nullptr);
      if (!m.ok()) return m.status();
      (*m)["knob"] = knob;
      (*m)["value"] = v;
      (*m)["fullMsPerFrame"] = fullTotal / truth.size();
      points.push_back(*m);
    }
    return ibr::Status::Ok();
  };
  const auto encoderKnobs = EncoderKnobs();
  // The encoder's knobs on the default scene: split "knob|value".
  {
    auto scene = PrepareScene(o.scene);
    if (!scene.ok()) return Fail(scene.status().message());
    std::vector<ibr::Frame> truth;
    std::vector<double> fullMs;
    if (auto st = RenderPath(*scene, &truth, &fullMs); !st.ok()) return Fail(st.message());
    double fullTotal = 0;
    for (double m : fullMs) fullTotal += m;
    for (auto& [kv, st] : encoderKnobs) {
      auto m = RunIbracSetting(*scene, truth, fullTotal, st, o.out, o.quiet, nullptr, nullptr);
      if (!m.ok()) return Fail(m.status().message());
      (*m)["knob"] = kv.substr(0, kv.find('|'));
      (*m)["value"] = kv.substr(kv.find('|') + 1);
      (*m)["fullMsPerFrame"] = fullTotal / truth.size();
      points.push_back(*m);
    }
  }
  // R_M's knobs: each needs its own ground truth.
  for (double step : {0.25, 0.5, 1.0}) {
    SceneOptions so = o.scene;
    so.step = step;
    if (auto st = runScene("ray step", fmt::format("{} mm", step), so, {}); !st.ok())
      return Fail(st.message());
  }
  for (const char* light : {"scene", "camera"}) {
    SceneOptions so = o.scene;
    so.light = light;
    if (auto st = runScene("light", light, so, {}); !st.ok()) return Fail(st.message());
  }
  for (int side : o.sizes) {
    SceneOptions so = o.scene;
    so.size = fmt::format("{}x{}", side, side);
    if (auto st = runScene("image size", std::to_string(side), so, {}); !st.ok())
      return Fail(st.message());
  }
  fs::remove(fs::path(o.out) / "setting.ibrac", ec);
  fs::remove(fs::path(o.out) / "ibrac.ibrac", ec);
  WriteSweep(o, points);
  fmt::print("wrote {}/sweep.json and sweep.md ({} points)\n", o.out, points.size());
  return 0;
}

}  // namespace app
