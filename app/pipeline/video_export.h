// Writing final frames as an MP4 (H.264 through libavformat and libx264) for sharing: what the
// GUI's "Export video" uses. Written to FILE.partial and renamed by Finish.
#pragma once

#include <memory>
#include <string>

#include "ibr/frame.h"
#include "ibr/status.h"

namespace app {

class Mp4Writer {
 public:
  // Odd sides are cropped to even ones (4:2:0). crf: x264's quality (18: visually lossless).
  static ibr::StatusOr<std::unique_ptr<Mp4Writer>> Create(const std::string& file, int width,
                                                          int height, int framesPerSecond = 30,
                                                          int crf = 18);
  ~Mp4Writer();
  ibr::Status Add(const ibr::Frame& frame);
  ibr::Status Finish();
  size_t frames() const { return frames_; }

  struct Av;

 private:
  Mp4Writer() = default;
  ibr::Status Drain(bool flush);
  std::unique_ptr<Av> av_;
  std::string file_, partial_;
  int width_ = 0, height_ = 0;
  size_t frames_ = 0;
  bool finished_ = false;
};

}  // namespace app
