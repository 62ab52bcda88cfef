// What the GUI has open: a volume (the server side: R_M and the encoder) whose sequence is
// encoded into an archive exactly as `ibrac encode` does, or an archive alone (client mode, no
// volume). Either way the panes come from decoding the archive with R_I. No Qt here.
#pragma once

#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/pipeline/archive_encode.h"
#include "app/pipeline/scene_setup.h"
#include "codec/archive.h"
#include "codec/archive_decoder.h"

namespace ui {

struct FrameStats {
  bool iframe = false;
  uint32_t reference = 0;      // the I-frame id it is predicted from (its own for an I-frame)
  double residualPercent = 0;  // of the image's pixels
  uint64_t bytes = 0;          // its chunk in the archive
  double psnr = std::nan("");  // against the full R_M render, when the volume is loaded
};

// The images of one frame, as the panes show them.
struct Panes {
  ibr::Frame final, reference, extracted, residual;
};

class Study {
 public:
  // A volume file or DICOM folder; nothing encoded yet (Encode).
  static ibr::StatusOr<std::unique_ptr<Study>> OpenVolume(const app::SceneOptions& options);
  // An archive alone: the client's view.
  static ibr::StatusOr<std::unique_ptr<Study>> OpenArchive(const std::string& file);

  bool hasVolume() const { return scene_.has_value(); }
  app::Scene* scene() { return scene_ ? &*scene_ : nullptr; }
  const app::SceneOptions& options() const { return options_; }
  // Volume mode: a new scene from changed options (transfer function, light, step, policy...).
  ibr::Status Reconfigure(const app::SceneOptions& options);

  // Volume mode: encodes the scene's path into `archive` with app::EncodeArchive (the same bytes
  // as `ibrac encode` with these options) and opens it. `progress(done, total)` returns false to
  // cancel: the archive then holds the frames done. With `psnr`, each frame is also rendered in
  // full to measure it.
  using Progress = std::function<bool(size_t, size_t)>;
  ibr::StatusOr<app::EncodeSummary> Encode(const std::string& archive, const Progress& progress,
                                           bool psnr);

  size_t frameCount() const { return stats_.size(); }
  const FrameStats& stats(size_t k) const { return stats_[k]; }
  const codec::ArchiveHeader& header() const { return reader_->header(); }
  const ibr::Camera& camera(size_t k) const { return reader_->frame(k).camera; }
  std::string archivePath() const { return archive_; }
  // Decodes frame k from the archive: final image, its I-frame, the extracted image (possible
  // hits magenta) and the residual image (Plate 1 colouring).
  ibr::StatusOr<Panes> Decode(size_t k);
  // R_M's full render of frame k's camera (volume mode).
  ibr::StatusOr<ibr::Frame> FullRender(size_t k);
  std::string Describe() const;

 private:
  Study() = default;
  ibr::Status Load(const std::string& archive);
  std::optional<app::Scene> scene_;
  app::SceneOptions options_;
  std::string archive_;
  std::unique_ptr<codec::ArchiveReader> reader_;
  std::unique_ptr<codec::ArchiveDecoder> decoder_;
  std::vector<FrameStats> stats_;
  std::map<uint32_t, size_t> iframeIndex_;  // I-frame id to its frame index
};

}  // namespace ui
