#include "app/pipeline/frame_io.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfStdIO.h>

#include <exception>
#include <fstream>

#include "app/output/file_output.h"

namespace app {

using ibr::Status;
using ibr::StatusCode;

Status WriteDepthExr(const ibr::Frame& frame, const std::string& path) {
  const int w = frame.width(), h = frame.height();
  return WriteReplacing(path, [&](const std::string& partial) {
    std::ofstream out(partial, std::ios::binary);
    try {
      Imf::StdOFStream stream(out, partial.c_str());
      Imf::Header header(w, h);
      header.compression() = Imf::ZIP_COMPRESSION;
      header.channels().insert("Z", Imf::Channel(Imf::FLOAT));
      Imf::FrameBuffer pixels;
      char* base = reinterpret_cast<char*>(const_cast<float*>(frame.depth.data()));
      pixels.insert("Z", Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * w));
      // No threads: the file's bytes are fixed. Its offset table is written when it closes,
      // where OpenEXR reports no error: the stream's state, checked below, does.
      Imf::OutputFile file(stream, header, 0);
      file.setFrameBuffer(pixels);
      file.writePixels(h);
    } catch (const std::exception& e) {
      return Status(StatusCode::kIoError, "cannot write " + path + ": " + e.what());
    }
    out.flush();
    if (!out) return Status(StatusCode::kIoError, "cannot write " + path);
    return Status::Ok();
  });
}

}  // namespace app
