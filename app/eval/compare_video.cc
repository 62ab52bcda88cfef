#include "app/eval/compare_video.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <fmt/core.h>

#include "app/output/error_line.h"
#include "codec/archive.h"
#include "codec/archive_decoder.h"
#include "ibr/checksum.h"
#include "ibr/image_metrics.h"
#include "ibr/stopwatch.h"

namespace app {

using ibr::Clock;
using ibr::Ms;

namespace fs = std::filesystem;
using nlohmann::json;

ibr::StatusOr<json> RunVideoSetting(Scene& scene, const SceneOptions& sceneOptions,
                                    const std::vector<ibr::Frame>& truth, double fullTotalMs,
                                    const VideoOptions& video, const std::string& label,
                                    const std::string& outDir, bool quiet) {
  const std::string file = (fs::path(outDir) / "video-setting.ibrac").string();
  std::vector<uint32_t> checksums;
  double encodeMs = 0;
  uint64_t colourBytes = 0;  // the AV1 units alone: what a codec's packets are
  auto observer = [&](size_t, size_t, const codec::EncodedVideoFrame& e, double) {
    checksums.push_back(ibr::FrameChecksum(e.finalImage));  // what a client shows (corrected)
    colourBytes += e.frame.unit.size();
    encodeMs += e.renderMs + e.warpMs + e.codeMs;
    return true;
  };
  auto sum = EncodeVideoArchive(scene, sceneOptions, video, file, observer);
  if (!sum.ok()) return sum.status();
  auto reader = codec::ArchiveReader::Open(file);
  if (!reader.ok()) return reader.status();
  codec::ArchiveDecoder decoder(**reader);
  const size_t n = truth.size();
  if ((*reader)->frameCount() != n)
    return ibr::Status(ibr::StatusCode::kInternal, label + ": frames lost");
  double decodeMs = 0, mean = 0, minimum = INFINITY, mse = 0;
  int worst = 0;  // the largest channel error a client shows
  for (size_t k = 0; k < n; ++k) {
    auto t0 = Clock::now();
    auto frame = decoder.DecodeFrame(k);
    decodeMs += Ms(t0, Clock::now());
    if (!frame.ok()) return frame.status();
    if (ibr::FrameChecksum(*frame) != checksums[k])
      return ibr::Status(ibr::StatusCode::kInternal, label + ": not bit-exact");
    // The bound holds against the render of the frame's own camera: the archive's binary32 pose.
    if (scene.maxError >= 0) {
      ibr::Frame own(frame->camera);
      scene.caster->RenderFrame(&own);
      worst = std::max(worst, ibr::MaxChannelError(*frame, own));
    }
    const double p = ibr::Psnr(*frame, truth[k]);
    mean += p / n;
    minimum = std::min(minimum, p);
    mse += 255.0 * 255.0 / std::pow(10.0, p / 10.0) / n;
  }
  if (scene.maxError >= 0 && worst > scene.maxError)
    return ibr::Status(ibr::StatusCode::kInternal,
                       fmt::format("{}: a pixel {} from the full render", label, worst));
  const double pixels = static_cast<double>(truth[0].PixelCount()) * n;
  const uint64_t bytes = (*reader)->fileBytes();
  json row = {{"method", label},
              {"bytes", bytes},
              {"bitsPerPixel", 8.0 * bytes / pixels},
              {"depthBitsPerPixel", 8.0 * sum->depthBytes / pixels},
              {"colourBytes", colourBytes},
              {"containerBytes", bytes - colourBytes - sum->depthBytes},
              {"psnrMean", mean},
              {"psnrMin", minimum},
              {"psnrSequence", 10.0 * std::log10(255.0 * 255.0 / mse)},
              {"encodeMs", encodeMs},
              {"encodeSpeedup", fullTotalMs / encodeMs},
              {"decodeSpeedup", fullTotalMs / decodeMs},
              {"maxError", worst},
              {"bitExact", true},
              {"decodedFrames", n}};
  if (!quiet)
    fmt::print(
        "{:32s} {:10d} bytes {:8.4f} bpp  PSNR mean {:6.2f} min {:6.2f}  encode {:.2f}x decode "
        "{:.2f}x\n",
        label, bytes, 8.0 * bytes / pixels, mean, minimum, fullTotalMs / encodeMs,
        fullTotalMs / decodeMs);
  std::error_code ec;
  fs::remove(file, ec);
  return row;
}

ibr::Status AddVideoRows(Scene& scene, const SceneOptions& sceneOptions,
                         const std::vector<ibr::Frame>& truth, double fullTotalMs,
                         const std::vector<int>& qualities, const std::string& variant,
                         const std::string& outDir, bool quiet, json* methods) {
  for (int q : qualities) {
    VideoOptions v;
    v.quality = q;
    v.warp = variant != "video-nowarp";
    if (variant == "video-exact") v.warpRules = "exact";  // the warp's rules before 2026-12-17
    if (variant == "video-final-image") v.source = "final-image";  // the paper's final image
    if (variant == "video-stream") v.warpMinDegrees = 0;  // as `ibrac serve` codes a stream
    if (variant != "video") v.lookahead = 0;  // the low-delay coding, with the warp or without
    auto row = RunVideoSetting(scene, sceneOptions, truth, fullTotalMs, v,
                               fmt::format("ibrac {} q {}", variant, q), outDir, quiet);
    if (!row.ok()) return row.status();
    (*row)["family"] = "ibrac-" + variant;
    (*row)["lookahead"] = LookaheadFor(v, scene.path);
    methods->push_back(*row);
  }
  return ibr::Status::Ok();
}

ibr::Status AddErrorBoundVideoRows(Scene& scene, const SceneOptions& sceneOptions,
                                   const std::vector<ibr::Frame>& truth, double fullTotalMs,
                                   const std::vector<int>& bounds, const std::string& outDir,
                                   bool quiet, json* methods) {
  const int kept = scene.maxError;
  for (int e : bounds) {
    scene.maxError = e;  // the error-bounded mode, as `--coding video --max-error E` encodes
    auto row = RunVideoSetting(scene, sceneOptions, truth, fullTotalMs, VideoOptions{},
                               fmt::format("ibrac video max error {}", e), outDir, quiet);
    scene.maxError = kept;
    if (!row.ok()) return row.status();
    (*row)["family"] = "ibrac-video-error-bound";
    (*row)["bound"] = e;
    methods->push_back(*row);
  }
  return ibr::Status::Ok();
}

}  // namespace app
