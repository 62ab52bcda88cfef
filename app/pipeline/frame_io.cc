#include "app/pipeline/frame_io.h"

#include <OpenImageIO/imageio.h>

#include <vector>

#include "app/output/file_output.h"

namespace app {

using ibr::Status;
using ibr::StatusCode;

namespace {
Status Write(const std::string& path, const OIIO::ImageSpec& spec, const void* pixels) {
  // The format comes from the final name; the bytes go to the partial file.
  auto out = OIIO::ImageOutput::create(path);
  if (!out) return Status(StatusCode::kIoError, "cannot create " + path + ": " + OIIO::geterror());
  return WriteReplacing(path, [&](const std::string& partial) {
    if (!out->open(partial, spec) || !out->write_image(spec.format, pixels) || !out->close())
      return Status(StatusCode::kIoError, "cannot write " + path + ": " + out->geterror());
    return Status::Ok();
  });
}
}  // namespace

Status WriteDepthExr(const ibr::Frame& frame, const std::string& path) {
  OIIO::ImageSpec spec(frame.width(), frame.height(), 1, OIIO::TypeDesc::FLOAT);
  spec.channelnames = {"Z"};
  spec.attribute("compression", "zip");
  return Write(path, spec, frame.depth.data());
}

}  // namespace app
