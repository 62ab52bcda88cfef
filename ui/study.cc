#include "ui/study.h"

#include <fmt/core.h>

#include "app/pipeline/plate_images.h"
#include "ibr/image_metrics.h"

namespace ui {

using ibr::Status;
using ibr::StatusCode;

ibr::StatusOr<std::unique_ptr<Study>> Study::OpenVolume(const app::SceneOptions& options) {
  auto scene = app::PrepareScene(options);
  if (!scene.ok()) return scene.status();
  std::unique_ptr<Study> s(new Study);
  s->scene_.emplace(std::move(*scene));
  s->options_ = options;
  return s;
}

ibr::StatusOr<std::unique_ptr<Study>> Study::OpenArchive(const std::string& file) {
  std::unique_ptr<Study> s(new Study);
  IBR_RETURN_IF_ERROR(s->Load(file));
  return s;
}

Status Study::Reconfigure(const app::SceneOptions& options) {
  auto scene = app::PrepareScene(options);
  if (!scene.ok()) return scene.status();
  scene_.emplace(std::move(*scene));
  options_ = options;
  return Status::Ok();
}

Status Study::Load(const std::string& archive) {
  decoder_.reset();
  reader_.reset();
  auto reader = codec::ArchiveReader::Open(archive);
  if (!reader.ok()) return reader.status();
  if ((*reader)->frameCount() == 0)
    return Status(StatusCode::kCorrupt, archive + ": the archive holds no frame");
  std::vector<FrameStats> old = std::move(stats_);
  reader_ = std::move(*reader);
  decoder_ = std::make_unique<codec::ArchiveDecoder>(*reader_);
  archive_ = archive;
  stats_.clear();
  iframeIndex_.clear();
  const double pixels = static_cast<double>(reader_->header().width) * reader_->header().height;
  for (size_t k = 0; k < reader_->frameCount(); ++k) {
    const codec::StoredFrame& f = reader_->frame(k);
    FrameStats st;
    st.iframe = f.type == codec::ChunkFrameType::kIFrame;
    st.reference = f.id;
    st.residualPercent = 100.0 * f.residualPixels / pixels;
    st.bytes = f.chunkBytes;
    if (f.frameIndex < old.size()) st.psnr = old[f.frameIndex].psnr;  // measured while encoding
    if (st.iframe) iframeIndex_[f.id] = k;
    stats_.push_back(st);
  }
  return Status::Ok();
}

ibr::StatusOr<app::EncodeSummary> Study::Encode(const std::string& archive,
                                                const Progress& progress, bool psnr) {
  if (!scene_) return Status(StatusCode::kInvalidArgument, "no volume is loaded");
  std::vector<FrameStats> measured(scene_->path.poses.size());  // in display order
  auto observer = [&](const app::EncodeProgress& p, const ibr::EncodedFrame& enc) {
    if (psnr) {
      ibr::Frame truth(enc.camera);
      scene_->caster->RenderFrame(&truth);
      measured[p.index].psnr = ibr::Psnr(enc.finalImage, truth);
    }
    return progress ? progress(p.done, p.count) : true;
  };
  auto sum = app::EncodeArchive(*scene_, options_, archive, codec::kDefaultResidualCoder, observer);
  if (!sum.ok()) return sum.status();
  if (sum->frames == 0) return *sum;  // cancelled before the first frame: no archive
  stats_ = std::move(measured);
  IBR_RETURN_IF_ERROR(Load(archive));
  return *sum;
}

ibr::StatusOr<Panes> Study::Decode(size_t k) {
  if (k >= frameCount()) return Status(StatusCode::kInvalidArgument, "no such frame");
  const codec::StoredFrame& f = reader_->frame(k);
  ibr::ExtractedImage extracted(f.camera);
  auto final = decoder_->DecodeFrame(k, &extracted);
  if (!final.ok()) return final.status();
  Panes p{*final, *final, *final, *final};
  // The video coding (archive v2) keeps no extracted image or residual: every pane shows the
  // final image (docs/gui.md).
  if (f.type == codec::ChunkFrameType::kVideo) return p;
  if (stats_[k].iframe) {
    p.residual = app::ResidualImage({}, *final, header().background);
    return p;
  }
  auto ref = iframeIndex_.find(f.id);
  if (ref == iframeIndex_.end())
    return Status(StatusCode::kNotFound, "the frame's I-frame is not in the archive");
  auto reference = decoder_->DecodeFrame(ref->second);
  if (!reference.ok()) return reference.status();
  p.reference = std::move(*reference);
  p.extracted = app::ExtractedImage(extracted.classes, extracted.rules, *final);
  p.residual = app::ResidualImage(extracted.classes, *final, header().background);
  return p;
}

ibr::StatusOr<ibr::Frame> Study::FullRender(size_t k) {
  if (!scene_) return Status(StatusCode::kInvalidArgument, "no volume is loaded");
  ibr::Frame truth(camera(k));
  scene_->caster->RenderFrame(&truth);
  return truth;
}

std::string Study::Describe() const {
  std::string what = scene_ ? options_.volume : archive_ + " (archive, no volume)";
  if (!reader_) return what;
  return fmt::format("{}  |  {} frames {}x{}", what, frameCount(), header().width, header().height);
}

}  // namespace ui
