#include "app/frame_io.h"

#include <OpenImageIO/imageio.h>

#include <vector>

namespace app {

using ibr::Status;
using ibr::StatusCode;

namespace {
Status Write(const std::string& path, const OIIO::ImageSpec& spec, const void* pixels) {
  auto out = OIIO::ImageOutput::create(path);
  if (!out) return Status(StatusCode::kIoError, "cannot create " + path + ": " + OIIO::geterror());
  if (!out->open(path, spec) || !out->write_image(spec.format, pixels) || !out->close())
    return Status(StatusCode::kIoError, "cannot write " + path + ": " + out->geterror());
  return Status::Ok();
}
}  // namespace

Status WriteColorPng(const ibr::Frame& frame, const std::string& path) {
  std::vector<uint8_t> rgb = ibr::RgbBytes(frame);
  OIIO::ImageSpec spec(frame.width(), frame.height(), 3, OIIO::TypeDesc::UINT8);
  return Write(path, spec, rgb.data());
}

Status WriteDepthExr(const ibr::Frame& frame, const std::string& path) {
  OIIO::ImageSpec spec(frame.width(), frame.height(), 1, OIIO::TypeDesc::FLOAT);
  spec.channelnames = {"Z"};
  spec.attribute("compression", "zip");
  return Write(path, spec, frame.depth.data());
}

}  // namespace app
