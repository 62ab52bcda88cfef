#include "app/pipeline/video_encode.h"

#include <cmath>
#include <filesystem>

#include <fmt/core.h>

#include "app/output/file_output.h"
#include "app/pipeline/archive_encode.h"
#include "codec/archive.h"
#include "codec/camera_coder.h"
#include "codec/lookahead_video.h"
#include "ibr/image_metrics.h"
#include "ibr/stopwatch.h"

namespace app {

int ErrorBoundQuality(int maxError) {
  // Exact: the layer's intra image carries nearly every frame (lossless AV1 cost 1.7x its bits,
  // docs/evaluation.md), so AV1 spends as little as it can on the frames beneath it.
  if (maxError <= 0) return 63;
  if (maxError <= 4) return 2 * maxError + 2;
  return std::clamp(static_cast<int>(std::lround(10.0 * std::log2(maxError))) - 10, 0, 63);
}

ibr::StatusOr<codec::VideoSettings> VideoSettingsFrom(const VideoOptions& v,
                                                      codec::Av1Layout* layout, int maxError) {
  if (!codec::ParseAv1Layout(v.layout, layout))
    return ibr::Status(ibr::StatusCode::kInvalidArgument,
                       "the colour layout must be gbr444, ycocg444, ycocg420 or ycocg-r10");
  if (v.quality < -1 || v.quality > 63 || v.depthQuality > 63 || v.depthQuality < -1 ||
      v.speed < -1 || v.speed > 8 || (v.anchorEvery < 1 && v.anchorEvery != -1))
    return ibr::Status(ibr::StatusCode::kInvalidArgument,
                       "the quality and the depth quality must be 0..63, the speed 0..8, anchors "
                       "at least 1 frame apart");
  if (v.bitrateKbps < 0 || !(v.fps > 0))
    return ibr::Status(ibr::StatusCode::kInvalidArgument,
                       "the bit rate must be at least 0 and the frame rate above 0");
  if (maxError >= 0 && v.source == "final-image")
    return ibr::Status(ibr::StatusCode::kInvalidArgument,
                       "the error bound is against the full render: not with the final-image "
                       "source");
  if (maxError >= 0 && v.bitrateKbps > 0)
    return ibr::Status(ibr::StatusCode::kInvalidArgument,
                       "an error bound sets the quality: it cannot go with a bit rate");
  if (v.source != "render" && v.source != "final-image")
    return ibr::Status(ibr::StatusCode::kInvalidArgument,
                       "the source must be render or final-image");
  if (v.source == "final-image" && v.lookahead > 0)
    return ibr::Status(ibr::StatusCode::kInvalidArgument,
                       "the final-image source is the low-delay coding's: it cannot go with "
                       "look-ahead");
  if (v.bitrateKbps > 0 && v.lookahead > 0)
    return ibr::Status(ibr::StatusCode::kInvalidArgument,
                       "a bit rate is the low-delay coding's: it cannot go with look-ahead");
  codec::VideoSettings s;
  const int quality = v.quality >= 0  ? v.quality
                      : maxError >= 0 ? ErrorBoundQuality(maxError)
                                      : kDefaultQuality;
  s.av1.quantizer = quality;
  s.maxError = maxError;
  s.av1.cpuUsed = v.speed >= 0 ? v.speed : maxError == 0 ? kExactSpeed : kDefaultSpeed;
  s.av1.layout = *layout;
  const bool likely = v.warpRules != "exact";
  s.anchorEvery = v.anchorEvery > 0 ? v.anchorEvery
                  : likely          ? kLikelyAnchorEvery
                                    : kExactAnchorEvery;
  s.warp = v.warp;
  s.warpMinDegrees = v.warpMinDegrees;
  s.depthQuality = v.depthQuality >= 0
                       ? v.depthQuality
                       : std::min(63, quality + (likely ? kLikelyDepthDelta : kExactDepthDelta));
  s.targetBytesPerFrame = v.bitrateKbps * 1000.0 / 8.0 / v.fps;
  if (v.source == "final-image") s.finalImageSource.emplace();  // ForScene fills it
  return s;
}

codec::VideoSettings ForScene(codec::VideoSettings settings, const Scene& scene) {
  if (settings.finalImageSource) settings.finalImageSource = scene.encoder;
  return settings;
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

// The path's frames through either encoder: the low-delay one (a frame out per camera) or the
// look-ahead one (frames out late, the rest at Finish).
struct PathEncoder {
  std::unique_ptr<codec::VideoEncoder> lowDelay;
  std::unique_ptr<codec::LookaheadVideoEncoder> lookahead;
  ibr::StatusOr<std::vector<codec::EncodedVideoFrame>> Encode(const ibr::Camera& camera) {
    if (lookahead) return lookahead->Encode(camera);
    auto e = lowDelay->Encode(camera);
    if (!e.ok()) return e.status();
    std::vector<codec::EncodedVideoFrame> out;
    out.push_back(std::move(e).value());
    return out;
  }
  ibr::StatusOr<std::vector<codec::EncodedVideoFrame>> Finish() {
    if (lookahead) return lookahead->Finish();
    return std::vector<codec::EncodedVideoFrame>{};
  }
};

ibr::StatusOr<PathEncoder> MakePathEncoder(const Scene& s, const codec::ArchiveHeader& header,
                                           const codec::VideoSettings& settings, int lookahead) {
  PathEncoder e;
  if (lookahead > 0) {
    auto enc = codec::LookaheadVideoEncoder::Create(*s.caster, header.Video(), settings, lookahead);
    if (!enc.ok()) return enc.status();
    e.lookahead = std::move(enc).value();
  } else {
    auto enc = codec::VideoEncoder::Create(*s.caster, header.Video(), settings);
    if (!enc.ok()) return enc.status();
    e.lowDelay = std::move(enc).value();
  }
  return e;
}

}  // namespace

void SetVideoCoding(const VideoOptions& video, codec::ArchiveHeader* header) {
  header->coding = codec::Coding::kVideo;
  header->predictedReferences = video.predictedReferences;
  header->lossyDepth = !video.losslessDepth;
  header->leanFrames = true;
  header->shortFrames = true;
  if (video.warpRules != "exact") codec::UseLikelyWarpRules(header);
}

int LookaheadFor(const VideoOptions& video, const ibr::CameraPath& path) {
  // rate control and the final-image source are the low-delay coding's
  if (video.bitrateKbps > 0 || video.source == "final-image") return 0;
  if (video.lookahead >= 0) return video.lookahead;
  if (!video.warp) return kLookahead;
  if (video.warpMinDegrees <= 0) return 0;
  for (size_t i = 1; i < path.poses.size(); ++i) {
    auto a = ibr::Camera::FromPose(path.poses[i - 1]), b = ibr::Camera::FromPose(path.poses[i]);
    if (a.ok() && b.ok() && codec::CameraMotionDegrees(*a, *b) >= video.warpMinDegrees) return 0;
  }
  return kLookahead;
}

namespace {

// Encodes the path's frames into `writer`, in display order.
ibr::StatusOr<VideoSummary> WriteVideoFrames(const ibr::CameraPath& path, PathEncoder& encoder,
                                             codec::ArchiveWriter& writer,
                                             const VideoObserver& observer) {
  VideoSummary sum;
  const size_t n = path.poses.size();
  // Writes the frames that came out; false once the observer cancels.
  auto write = [&](std::vector<codec::EncodedVideoFrame> frames) -> ibr::StatusOr<bool> {
    for (const codec::EncodedVideoFrame& e : frames) {
      const uint64_t before = writer.bytesWritten();
      IBR_RETURN_IF_ERROR(writer.AddVideoFrame(e.frame));
      if (e.correction)
        IBR_RETURN_IF_ERROR(writer.AddCorrection(e.frame.frameIndex, *e.correction));
      const double psnr = ibr::Psnr(e.finalImage, e.render);
      Add(&sum, e, writer.bytesWritten() - before, psnr);
      if (observer && !observer(sum.frames - 1, n, e, psnr)) return false;
    }
    return true;
  };
  ibr::StatusOr<bool> going = true;
  for (size_t i = 0; i < n && *going; ++i) {
    // binary32 eye, target and up: 4 bytes a changed value (docs/format.md, pose change)
    auto cam = ibr::Camera::FromPose(codec::Binary32Pose(path.poses[i]));
    if (!cam.ok()) return cam.status();
    auto frames = encoder.Encode(*cam);
    if (!frames.ok()) return frames.status();
    going = write(std::move(frames).value());
    if (!going.ok()) return going.status();
  }
  if (*going) {
    auto frames = encoder.Finish();
    if (!frames.ok()) return frames.status();
    going = write(std::move(frames).value());
    if (!going.ok()) return going.status();
  }
  sum.cancelled = !*going;
  IBR_RETURN_IF_ERROR(writer.Finish());
  sum.bytes = writer.bytesWritten();
  return sum;
}

}  // namespace

ibr::StatusOr<VideoSummary> EncodeVideoArchive(Scene& s, const SceneOptions& options,
                                               const VideoOptions& video, const std::string& out,
                                               const VideoObserver& observer,
                                               const ibr::CameraPath* otherPath) {
  const ibr::CameraPath& path = otherPath ? *otherPath : s.path;
  auto cameras = PathCameras(path);  // at least one, all of one size
  if (!cameras.ok()) return cameras.status();
  codec::ArchiveHeader header = s.Header();
  header.width = (*cameras)[0].width();  // the path's image size
  header.height = (*cameras)[0].height();
  header.metaJson = s.MetaJson(options, codec::Coding::kVideo);
  SetVideoCoding(video, &header);
  auto settings = VideoSettingsFrom(video, &header.layout, s.maxError);
  if (!settings.ok()) return settings.status();
  const int lookahead = s.maxError >= 0 ? 0 : LookaheadFor(video, path);  // bound: low delay
  if (s.maxError >= 0 && video.lookahead > 0)
    return ibr::Status(ibr::StatusCode::kInvalidArgument,
                       "the error-bounded video coding is the low-delay coding's: no look-ahead");
  auto encoder = MakePathEncoder(s, header, ForScene(*settings, s), lookahead);
  if (!encoder.ok()) return encoder.status();
  // Written beside the target and renamed when complete (app/output/file_output.h).
  auto writer = codec::ArchiveWriter::Create(PartialName(out), header);
  if (!writer.ok()) return writer.status();
  auto sum = WriteVideoFrames(path, *encoder, **writer, observer);
  IBR_RETURN_IF_ERROR(Commit(out, sum.status()));
  return sum;
}

}  // namespace app
