#include "codec/jpeg_xl.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <mutex>

#include <jxl/decode_cxx.h>
#include <jxl/encode_cxx.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace codec {

using ibr::Status;
using ibr::StatusCode;

namespace {

// libjxl's parallel runner on TBB: init with the arena's concurrency, then every index of the
// range with the worker's index in the arena as libjxl's thread id.
JxlParallelRetCode TbbRunner(void* /*runner*/, void* opaque, JxlParallelRunInit init,
                             JxlParallelRunFunction func, uint32_t start, uint32_t end) {
  const int threads = tbb::this_task_arena::max_concurrency();
  if (init(opaque, static_cast<size_t>(threads)) != 0) return -1;
  tbb::parallel_for(start, end, [&](uint32_t i) {
    func(opaque, i, static_cast<size_t>(tbb::this_task_arena::current_thread_index()));
  });
  return 0;
}

// libjxl 0.7 prints its reasons for refusing a stream to stderr (JXL_API_ERROR, unconditional),
// which would break the one-line error of a damaged archive: while any thread decodes, file
// descriptor 2 points at /dev/null (what other threads write to stderr in that window is lost;
// the decoder side writes its own error only after the decode returns).
class QuietStderr {
 public:
  QuietStderr() {
    std::lock_guard lock(mutex_);
    if (users_++ > 0) return;
    std::fflush(stderr);
    saved_ = dup(2);
    const int null = open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved_ >= 0 && null >= 0) dup2(null, 2);
    if (null >= 0) close(null);
  }
  ~QuietStderr() {
    std::lock_guard lock(mutex_);
    if (--users_ > 0) return;
    std::fflush(stderr);
    if (saved_ >= 0) {
      dup2(saved_, 2);
      close(saved_);
    }
    saved_ = -1;
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  static inline std::mutex mutex_;
  static inline int users_ = 0, saved_ = -1;
};

JxlPixelFormat Format(const JxlPlaneShape& s) {
  return {static_cast<uint32_t>(s.channels), s.bitsPerSample > 8 ? JXL_TYPE_UINT16 : JXL_TYPE_UINT8,
          JXL_NATIVE_ENDIAN, 0};
}

bool Drain(JxlEncoder* enc, std::vector<uint8_t>* out) {
  out->resize(1 << 16);
  uint8_t* next = out->data();
  size_t avail = out->size();
  for (;;) {
    const JxlEncoderStatus st = JxlEncoderProcessOutput(enc, &next, &avail);
    if (st != JXL_ENC_NEED_MORE_OUTPUT) {
      out->resize(static_cast<size_t>(next - out->data()));
      return st == JXL_ENC_SUCCESS;
    }
    const size_t used = static_cast<size_t>(next - out->data());
    out->resize(out->size() * 2);
    next = out->data() + used;
    avail = out->size() - used;
  }
}

bool InfoMatches(const JxlBasicInfo& info, const JxlPlaneShape& s) {
  return info.xsize == static_cast<uint32_t>(s.width) &&
         info.ysize == static_cast<uint32_t>(s.height) &&
         info.num_color_channels == static_cast<uint32_t>(s.channels) &&
         info.bits_per_sample == static_cast<uint32_t>(s.bitsPerSample) &&
         info.exponent_bits_per_sample == 0 && info.alpha_bits == 0 &&
         info.num_extra_channels == 0 && !info.have_animation;
}

}  // namespace

std::vector<uint8_t> EncodeJxlLossless(std::span<const uint8_t> pixels, const JxlPlaneShape& shape,
                                       int effort) {
  std::vector<uint8_t> out;
  if (pixels.size() != shape.Bytes() || shape.width < 1 || shape.height < 1) return out;
  JxlEncoderPtr enc = JxlEncoderMake(nullptr);
  JxlEncoderSetParallelRunner(enc.get(), TbbRunner, nullptr);
  JxlBasicInfo info;
  JxlEncoderInitBasicInfo(&info);
  info.xsize = static_cast<uint32_t>(shape.width);
  info.ysize = static_cast<uint32_t>(shape.height);
  info.bits_per_sample = static_cast<uint32_t>(shape.bitsPerSample);
  info.num_color_channels = static_cast<uint32_t>(shape.channels);
  info.uses_original_profile = JXL_TRUE;  // lossless: no XYB
  JxlColorEncoding colour;
  JxlColorEncodingSetToSRGB(&colour, shape.channels == 1 ? JXL_TRUE : JXL_FALSE);
  JxlEncoderFrameSettings* settings = JxlEncoderFrameSettingsCreate(enc.get(), nullptr);
  const JxlPixelFormat format = Format(shape);
  if (JxlEncoderSetBasicInfo(enc.get(), &info) != JXL_ENC_SUCCESS ||
      JxlEncoderSetColorEncoding(enc.get(), &colour) != JXL_ENC_SUCCESS ||
      JxlEncoderSetFrameLossless(settings, JXL_TRUE) != JXL_ENC_SUCCESS ||
      JxlEncoderFrameSettingsSetOption(settings, JXL_ENC_FRAME_SETTING_EFFORT, effort) !=
          JXL_ENC_SUCCESS ||
      JxlEncoderAddImageFrame(settings, &format, pixels.data(), pixels.size()) != JXL_ENC_SUCCESS)
    return {};
  JxlEncoderCloseInput(enc.get());
  if (!Drain(enc.get(), &out)) out.clear();
  return out;
}

Status DecodeJxlLossless(std::span<const uint8_t> data, const JxlPlaneShape& shape,
                         std::vector<uint8_t>* pixels) {
  const Status corrupt(StatusCode::kCorrupt, "JPEG XL plane damaged or not the frame's shape");
  const QuietStderr quiet;
  JxlDecoderPtr dec = JxlDecoderMake(nullptr);
  if (JxlDecoderSetParallelRunner(dec.get(), TbbRunner, nullptr) != JXL_DEC_SUCCESS ||
      JxlDecoderSubscribeEvents(dec.get(), JXL_DEC_BASIC_INFO | JXL_DEC_FULL_IMAGE) !=
          JXL_DEC_SUCCESS ||
      JxlDecoderSetKeepOrientation(dec.get(), JXL_TRUE) != JXL_DEC_SUCCESS ||
      JxlDecoderSetInput(dec.get(), data.data(), data.size()) != JXL_DEC_SUCCESS)
    return corrupt;
  JxlDecoderCloseInput(dec.get());
  const JxlPixelFormat format = Format(shape);
  bool haveInfo = false, haveBuffer = false;
  for (;;) {
    const JxlDecoderStatus st = JxlDecoderProcessInput(dec.get());
    if (st == JXL_DEC_BASIC_INFO) {
      JxlBasicInfo info;
      if (JxlDecoderGetBasicInfo(dec.get(), &info) != JXL_DEC_SUCCESS || !InfoMatches(info, shape))
        return corrupt;
      haveInfo = true;
    } else if (st == JXL_DEC_NEED_IMAGE_OUT_BUFFER) {
      size_t size = 0;
      if (!haveInfo || haveBuffer ||
          JxlDecoderImageOutBufferSize(dec.get(), &format, &size) != JXL_DEC_SUCCESS ||
          size != shape.Bytes())
        return corrupt;
      pixels->assign(size, 0);
      if (JxlDecoderSetImageOutBuffer(dec.get(), &format, pixels->data(), size) != JXL_DEC_SUCCESS)
        return corrupt;
      haveBuffer = true;
    } else if (st == JXL_DEC_FULL_IMAGE) {
      return haveBuffer ? Status::Ok() : corrupt;  // the first (and only) frame
    } else {
      return corrupt;  // an error, truncation, or the end before an image
    }
  }
}

}  // namespace codec
