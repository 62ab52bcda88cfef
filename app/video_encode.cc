#include "app/video_encode.h"

#include <cmath>
#include <filesystem>

#include <fmt/core.h>

#include "app/command_util.h"
#include "codec/archive.h"
#include "ibr/image_metrics.h"

namespace app {

ibr::StatusOr<codec::VideoSettings> VideoSettingsFrom(const VideoOptions& v,
                                                      codec::Av1Layout* layout) {
  if (!codec::ParseAv1Layout(v.layout, layout))
    return ibr::Status(ibr::StatusCode::kInvalidArgument,
                       "--layout must be gbr444, ycocg444 or ycocg420");
  if (v.quality < 0 || v.quality > 63 || v.depthQuality > 63 || v.depthQuality < -1 || v.speed < 0 || v.speed > 8 || v.anchorEvery < 1)
    return ibr::Status(ibr::StatusCode::kInvalidArgument,
                       "--quality 0..63, --speed 0..8, --anchor-every at least 1");
  codec::VideoSettings s;
  s.av1.quantizer = v.quality;
  s.av1.cpuUsed = v.speed;
  s.av1.layout = *layout;
  s.anchorEvery = v.anchorEvery;
  s.warp = v.warp;
  s.warpMinDegrees = v.warpMinDegrees;
  s.depthQuality = v.depthQuality >= 0 ? v.depthQuality : std::min(63, v.quality + 24);
  return s;
}

namespace {

void Add(VideoSummary* sum, const codec::EncodedVideoFrame& e, uint64_t bytes, double psnr) {
  ++sum->frames;
  sum->warped += e.frame.warped;
  sum->anchors += e.frame.anchor;
  sum->bytes += bytes;
  sum->depthBytes += e.frame.depth.size();
  sum->possibleHits += e.possibleHits;
  sum->psnrSum += psnr;
  sum->psnrMin = std::min(sum->psnrMin, psnr);
  sum->renderMs += e.renderMs, sum->warpMs += e.warpMs, sum->codeMs += e.codeMs;
}

}  // namespace

ibr::StatusOr<VideoSummary> EncodeVideoArchive(Scene& s, const SceneOptions& options,
                                               const VideoOptions& video, const std::string& out,
                                               const VideoObserver& observer) {
  codec::ArchiveHeader header = s.Header();
  header.metaJson = s.MetaJson(options);
  header.coding = codec::Coding::kVideo;
  header.predictedReferences = video.predictedReferences;
  header.lossyDepth = !video.losslessDepth;
  auto settings = VideoSettingsFrom(video, &header.layout);
  if (!settings.ok()) return settings.status();
  const std::string partial = out + ".partial";
  auto writer = codec::ArchiveWriter::Create(partial, header);
  if (!writer.ok()) return writer.status();
  auto encoder = codec::VideoEncoder::Create(*s.caster, header.Video(), *settings);
  if (!encoder.ok()) return encoder.status();
  VideoSummary sum;
  const size_t n = s.path.poses.size();
  for (size_t i = 0; i < n; ++i) {
    auto cam = ibr::Camera::FromPose(s.path.poses[i]);
    if (!cam.ok()) return cam.status();
    auto enc = (*encoder)->Encode(*cam);
    if (!enc.ok()) return enc.status();
    const uint64_t before = (*writer)->bytesWritten();
    IBR_RETURN_IF_ERROR((*writer)->AddVideoFrame(enc->frame));
    const double psnr = ibr::Psnr(enc->finalImage, enc->render);
    Add(&sum, *enc, (*writer)->bytesWritten() - before, psnr);
    if (observer && !observer(i, n, *enc, psnr)) {
      sum.cancelled = true;
      break;
    }
  }
  IBR_RETURN_IF_ERROR((*writer)->Finish());
  sum.bytes = (*writer)->bytesWritten();
  std::error_code ec;
  std::filesystem::rename(partial, out, ec);
  if (ec)
    return ibr::Status(ibr::StatusCode::kIoError,
                       "cannot rename " + partial + " to " + out + ": " + ec.message());
  return sum;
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
      8.0 * sum->depthBytes / pixels, sum->psnrSum / std::max<size_t>(1, sum->frames),
      sum->psnrMin, sum->renderMs, sum->warpMs, sum->codeMs);
  return 0;
}

}  // namespace app
