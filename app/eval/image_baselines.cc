#include "app/eval/image_baselines.h"

#include <fcntl.h>
#include <unistd.h>

#include <csetjmp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

// jpeglib.h wants FILE and size_t declared before it.
#include <gif_lib.h>
#include <jpeglib.h>

#include "app/output/png_writer.h"

namespace app {

namespace {

// libjpeg's errors return to the setjmp in CompressJpeg (its documented way out).
struct JpegError {
  jpeg_error_mgr mgr;
  std::jmp_buf back;
};

// Only C objects live between the setjmp and a longjmp to it.
bool CompressJpeg(jpeg_compress_struct* c, const uint8_t* rgb, int w, int quality) {
  JpegError* err = reinterpret_cast<JpegError*>(c->err);
  if (setjmp(err->back)) return false;
  jpeg_set_defaults(c);
  jpeg_set_quality(c, quality, TRUE);
  jpeg_start_compress(c, TRUE);
  while (c->next_scanline < c->image_height) {
    JSAMPROW row = const_cast<JSAMPROW>(rgb + static_cast<size_t>(c->next_scanline) * 3 * w);
    jpeg_write_scanlines(c, &row, 1);
  }
  jpeg_finish_compress(c);
  return true;
}

// Baseline JPEG of 8-bit RGB at `quality`, libjpeg's defaults otherwise (4:2:0, standard
// Huffman tables), as a JFIF file.
bool WriteJpeg(const std::vector<uint8_t>& rgb, int w, int h, int quality,
               const std::string& file) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> out(std::fopen(file.c_str(), "wb"), std::fclose);
  if (!out) return false;
  jpeg_compress_struct c{};
  JpegError err{};
  c.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = [](j_common_ptr info) {
    std::longjmp(reinterpret_cast<JpegError*>(info->err)->back, 1);
  };
  jpeg_create_compress(&c);
  jpeg_stdio_dest(&c, out.get());
  c.image_width = static_cast<JDIMENSION>(w);
  c.image_height = static_cast<JDIMENSION>(h);
  c.input_components = 3;
  c.in_color_space = JCS_RGB;
  const bool ok = CompressJpeg(&c, rgb.data(), w, quality);
  jpeg_destroy_compress(&c);
  return ok && std::fflush(out.get()) == 0;
}

// GIF87a of the colours quantized to 256 by giflib's median cut.
bool WriteGif(const std::vector<uint8_t>& rgb, int w, int h, const std::string& file) {
  const size_t n = static_cast<size_t>(w) * h;
  std::vector<GifByteType> r(n), g(n), b(n), index(n);
  for (size_t i = 0; i < n; ++i) r[i] = rgb[3 * i], g[i] = rgb[3 * i + 1], b[i] = rgb[3 * i + 2];
  int colours = 256;
  std::vector<GifColorType> palette(256);
  if (GifQuantizeBuffer(w, h, &colours, r.data(), g.data(), b.data(), index.data(),
                        palette.data()) != GIF_OK)
    return false;
  // Opened here, not by EGifOpenFileName, which creates the file readable by its owner alone
  // (mode 0600): the GIF gets the umask's mode as the PNG and the JPEG beside it do.
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0666);
  if (fd < 0) return false;
  int error = 0;
  GifFileType* gif = EGifOpenFileHandle(fd, &error);  // closed with it by EGifCloseFile
  if (!gif) {
    ::close(fd);
    return false;
  }
  ColorMapObject* map = GifMakeMapObject(256, palette.data());
  bool ok = map && EGifPutScreenDesc(gif, w, h, 8, 0, map) == GIF_OK &&
            EGifPutImageDesc(gif, 0, 0, w, h, false, nullptr) == GIF_OK;
  for (int y = 0; ok && y < h; ++y)
    ok = EGifPutLine(gif, index.data() + static_cast<size_t>(y) * w, w) == GIF_OK;
  GifFreeMapObject(map);
  return EGifCloseFile(gif, &error) == GIF_OK && ok;
}

}  // namespace

size_t ImageFileBytes(const ibr::Frame& frame, const std::string& file, const std::string& format) {
  const int w = frame.width(), h = frame.height();
  bool ok = false;
  if (format == "png")
    ok = WritePng(frame, file).ok();
  else if (format == "jpeg75")
    ok = WriteJpeg(ibr::RgbBytes(frame), w, h, 75, file);
  else if (format == "gif")
    ok = WriteGif(ibr::RgbBytes(frame), w, h, file);
  std::error_code ec;
  const auto bytes = ok ? std::filesystem::file_size(file, ec) : 0;
  return ec ? 0 : static_cast<size_t>(bytes);
}

}  // namespace app
