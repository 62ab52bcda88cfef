#include "app/pipeline/archive_encode.h"

#include <filesystem>
#include <optional>

#include <fmt/core.h>

#include "app/output/file_output.h"
#include "app/pipeline/archive_export.h"
#include "codec/archive.h"
#include "ibr/stopwatch.h"

namespace app {

using ibr::Clock;
using ibr::Ms;

std::string ReferenceNames(const ibr::References& refs) {
  return refs.second ? fmt::format("{}+{}", refs.primary, *refs.second)
                     : std::to_string(refs.primary);
}

ibr::StatusOr<std::vector<ibr::Camera>> PathCameras(const ibr::CameraPath& path) {
  if (path.poses.empty())
    return ibr::Status(ibr::StatusCode::kInvalidArgument, "the camera path has no frame");
  const int w = path.poses[0].width, h = path.poses[0].height;
  std::vector<ibr::Camera> cameras;
  for (const ibr::CameraPose& pose : path.poses) {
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
                                           const FrameObserver& observer,
                                           const ibr::CameraPath* otherPath) {
  auto cameras = PathCameras(otherPath ? *otherPath : s.path);
  if (!cameras.ok()) return cameras.status();
  codec::ArchiveHeader header = s.Header();
  header.width = (*cameras)[0].width();  // the path's image size
  header.height = (*cameras)[0].height();
  header.metaJson = s.MetaJson(options);
  // Written beside the target and renamed when complete: an existing archive is never lost to
  // a failed or interrupted export; a failed one leaves nothing (app/output/file_output.h), a
  // killed one a .partial file that reads up to its last complete frame.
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
    auto exported = WriteFrame(writer->get(), next->index, enc, s.iframeStep, s.planeCoding,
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

}  // namespace app
