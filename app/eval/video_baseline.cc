#include "app/eval/video_baseline.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavutil/error.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

#include "ibr/image_metrics.h"
#include "ibr/stopwatch.h"

namespace app {

using ibr::Status;
using ibr::StatusCode;

namespace {

std::string AvError(int err) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(err, buf, sizeof(buf));
  return buf;
}

struct Av {
  AVCodecContext* enc = nullptr;
  AVCodecContext* dec = nullptr;
  AVFrame* frame = nullptr;
  AVFrame* out = nullptr;
  AVPacket* packet = nullptr;
  SwsContext* toYuv = nullptr;
  SwsContext* toRgb = nullptr;
  ~Av() {
    avcodec_free_context(&enc);
    avcodec_free_context(&dec);
    av_frame_free(&frame);
    av_frame_free(&out);
    av_packet_free(&packet);
    sws_freeContext(toYuv);
    sws_freeContext(toRgb);
  }
};

// Opens the encoder with `options` (its private ones first, then the context's) and the
// decoder of the same codec, and allocates the frames and the RGB-to-encoder conversion.
Status OpenCodecs(const AVCodec* codec, const std::string& encoderName,
                  const std::map<std::string, std::string>& options, AVPixelFormat pixFmt, int w,
                  int h, Av* av) {
  av->enc = avcodec_alloc_context3(codec);
  av->enc->width = w;
  av->enc->height = h;
  av->enc->pix_fmt = pixFmt;
  av->enc->time_base = {1, 25};
  av->enc->framerate = {25, 1};
  av->enc->thread_count = 0;
  for (const auto& [k, v] : options) {
    if (k == "pix_fmt") continue;
    int r = av_opt_set(av->enc->priv_data, k.c_str(), v.c_str(), 0);
    if (r < 0) r = av_opt_set(av->enc, k.c_str(), v.c_str(), 0);
    if (r < 0)
      return Status(StatusCode::kInvalidArgument,
                    encoderName + ": option " + k + ": " + AvError(r));
  }
  if (int r = avcodec_open2(av->enc, codec, nullptr); r < 0)
    return Status(StatusCode::kInternal, encoderName + ": " + AvError(r));
  const AVCodec* decoder = avcodec_find_decoder(codec->id);
  av->dec = avcodec_alloc_context3(decoder);
  if (av->enc->extradata_size > 0) {
    av->dec->extradata =
        static_cast<uint8_t*>(av_mallocz(av->enc->extradata_size + AV_INPUT_BUFFER_PADDING_SIZE));
    std::memcpy(av->dec->extradata, av->enc->extradata, av->enc->extradata_size);
    av->dec->extradata_size = av->enc->extradata_size;
  }
  av->dec->thread_count = 1;
  if (int r = avcodec_open2(av->dec, decoder, nullptr); r < 0)
    return Status(StatusCode::kInternal, "decoder: " + AvError(r));
  av->frame = av_frame_alloc();
  av->frame->format = pixFmt;
  av->frame->width = w;
  av->frame->height = h;
  av_frame_get_buffer(av->frame, 0);
  av->out = av_frame_alloc();
  av->packet = av_packet_alloc();
  av->toYuv =
      sws_getContext(w, h, AV_PIX_FMT_RGB24, w, h, pixFmt, SWS_BICUBIC, nullptr, nullptr, nullptr);
  return Status::Ok();
}

// The frames through the opened encoder and each packet at once through the decoder: bytes,
// encode time and every decoded frame's PSNR against its source.
class CodecLoop {
 public:
  CodecLoop(Av* av, const std::vector<ibr::Frame>& frames, VideoCodecRun* run)
      : av_(*av),
        frames_(frames),
        run_(*run),
        w_(frames[0].width()),
        h_(frames[0].height()),
        rgb_(static_cast<size_t>(w_) * h_ * 3) {}
  Status Run();

 private:
  Status DrainDecoder();
  Status DrainEncoder();
  Av& av_;
  const std::vector<ibr::Frame>& frames_;
  VideoCodecRun& run_;
  int w_, h_;
  std::vector<uint8_t> rgb_;
};

Status CodecLoop::DrainDecoder() {
  while (true) {
    int r = avcodec_receive_frame(av_.dec, av_.out);
    if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return Status::Ok();
    if (r < 0) return Status(StatusCode::kInternal, "decode: " + AvError(r));
    if (run_.decodedFrames >= frames_.size())
      return Status(StatusCode::kInternal, "decoder gave more frames than were encoded");
    uint8_t* dst[1] = {rgb_.data()};
    int stride[1] = {3 * w_};
    // The decoder's own output format (an RGB H.264 stream decodes to planar GBR).
    av_.toRgb =
        sws_getCachedContext(av_.toRgb, w_, h_, static_cast<AVPixelFormat>(av_.out->format), w_, h_,
                             AV_PIX_FMT_RGB24, SWS_BICUBIC, nullptr, nullptr, nullptr);
    if (!av_.toRgb)
      return Status(StatusCode::kInternal, "no conversion from the decoder's pixel format");
    sws_scale(av_.toRgb, av_.out->data, av_.out->linesize, 0, h_, dst, stride);
    const ibr::Frame& truth = frames_[run_.decodedFrames];
    ibr::Frame f(truth.camera);
    for (size_t i = 0; i < f.PixelCount(); ++i) {
      f.color[i] = {rgb_[3 * i], rgb_[3 * i + 1], rgb_[3 * i + 2], 255};
      const ibr::Rgba8 t = truth.color[i];
      run_.maxError = std::max({run_.maxError, std::abs(rgb_[3 * i] - t.r),
                                std::abs(rgb_[3 * i + 1] - t.g), std::abs(rgb_[3 * i + 2] - t.b)});
    }
    run_.psnr.push_back(ibr::Psnr(f, truth));
    ++run_.decodedFrames;
  }
}

Status CodecLoop::DrainEncoder() {
  while (true) {
    auto t0 = ibr::Clock::now();
    int r = avcodec_receive_packet(av_.enc, av_.packet);
    run_.encodeMs += ibr::MsSince(t0);
    if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return Status::Ok();
    if (r < 0) return Status(StatusCode::kInternal, "encode: " + AvError(r));
    run_.bytes += static_cast<uint64_t>(av_.packet->size);
    int s = avcodec_send_packet(av_.dec, av_.packet);
    av_packet_unref(av_.packet);
    if (s < 0) return Status(StatusCode::kInternal, "decode: " + AvError(s));
    IBR_RETURN_IF_ERROR(DrainDecoder());
  }
}

Status CodecLoop::Run() {
  for (size_t k = 0; k < frames_.size(); ++k) {
    for (size_t i = 0; i < frames_[k].PixelCount(); ++i) {
      rgb_[3 * i] = frames_[k].color[i].r;
      rgb_[3 * i + 1] = frames_[k].color[i].g;
      rgb_[3 * i + 2] = frames_[k].color[i].b;
    }
    av_frame_make_writable(av_.frame);
    const uint8_t* src[1] = {rgb_.data()};
    int stride[1] = {3 * w_};
    auto t0 = ibr::Clock::now();
    sws_scale(av_.toYuv, src, stride, 0, h_, av_.frame->data, av_.frame->linesize);
    av_.frame->pts = static_cast<int64_t>(k);
    int r = avcodec_send_frame(av_.enc, av_.frame);
    run_.encodeMs += ibr::MsSince(t0);
    if (r < 0) return Status(StatusCode::kInternal, "encode: " + AvError(r));
    IBR_RETURN_IF_ERROR(DrainEncoder());
  }
  avcodec_send_frame(av_.enc, nullptr);
  IBR_RETURN_IF_ERROR(DrainEncoder());
  avcodec_send_packet(av_.dec, nullptr);
  return DrainDecoder();
}

}  // namespace

ibr::StatusOr<VideoCodecRun> RunVideoCodec(const std::vector<ibr::Frame>& frames,
                                           const std::string& encoderName,
                                           const std::map<std::string, std::string>& options,
                                           const std::string& label) {
  if (frames.empty()) return Status(StatusCode::kInvalidArgument, "no frames");
  av_log_set_level(AV_LOG_ERROR);
  const AVCodec* codec = avcodec_find_encoder_by_name(encoderName.c_str());
  if (!codec) return Status(StatusCode::kUnsupported, "libavcodec has no encoder " + encoderName);
  // "pix_fmt" chooses what the encoder gets (default yuv420p; gbrp or rgb24 keep RGB exactly).
  AVPixelFormat pixFmt = AV_PIX_FMT_YUV420P;
  if (auto it = options.find("pix_fmt"); it != options.end()) {
    pixFmt = av_get_pix_fmt(it->second.c_str());
    if (pixFmt == AV_PIX_FMT_NONE)
      return Status(StatusCode::kInvalidArgument, "unknown pix_fmt " + it->second);
  }
  Av av;
  IBR_RETURN_IF_ERROR(
      OpenCodecs(codec, encoderName, options, pixFmt, frames[0].width(), frames[0].height(), &av));
  VideoCodecRun run;
  run.label = label;
  run.bytes = static_cast<uint64_t>(std::max(0, av.enc->extradata_size));
  CodecLoop loop(&av, frames, &run);
  IBR_RETURN_IF_ERROR(loop.Run());
  return run;
}

}  // namespace app
