#include "app/output/png_writer.h"

#include <png.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "app/output/file_output.h"

namespace app {

ibr::Status WritePng(const ibr::Frame& frame, const std::string& path) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(frame.width());
  image.height = static_cast<png_uint_32>(frame.height());
  image.format = PNG_FORMAT_RGB;
  std::vector<uint8_t> rgb = ibr::RgbBytes(frame);
  return WriteReplacing(path, [&](const std::string& partial) {
    errno = 0;
    if (!png_image_write_to_file(&image, partial.c_str(), 0, rgb.data(), 0, nullptr))
      return ibr::Status(ibr::StatusCode::kIoError,
                         "cannot write " + path + ": " +
                             (errno ? std::strerror(errno) : std::string(image.message)));
    return ibr::Status::Ok();
  });
}

}  // namespace app
