#include "app/pipeline/video_export.h"

#include <filesystem>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

namespace app {

using ibr::Status;
using ibr::StatusCode;

struct Mp4Writer::Av {
  AVFormatContext* format = nullptr;
  AVCodecContext* enc = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  SwsContext* toYuv = nullptr;
  bool headerWritten = false;
  ~Av() {
    avcodec_free_context(&enc);
    av_frame_free(&frame);
    av_packet_free(&packet);
    sws_freeContext(toYuv);
    if (format) {
      if (format->pb) avio_closep(&format->pb);
      avformat_free_context(format);
    }
  }
};

namespace {
Status AvFail(const std::string& what, int err) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(err, buf, sizeof(buf));
  return Status(StatusCode::kIoError, what + ": " + buf);
}
}  // namespace

Mp4Writer::~Mp4Writer() {
  if (!finished_ && !partial_.empty()) {
    av_.reset();
    std::error_code ec;
    std::filesystem::remove(partial_, ec);
  }
}

ibr::StatusOr<std::unique_ptr<Mp4Writer>> Mp4Writer::Create(const std::string& file, int width,
                                                            int height, int fps, int crf) {
  const int w = width & ~1, h = height & ~1;
  if (w < 2 || h < 2)
    return Status(StatusCode::kInvalidArgument, "a video needs frames of at least 2x2 pixels");
  av_log_set_level(AV_LOG_ERROR);
  std::unique_ptr<Mp4Writer> m(new Mp4Writer);
  m->av_ = std::make_unique<Av>();
  m->file_ = file;
  m->partial_ = file + ".partial";
  m->width_ = w;
  m->height_ = h;
  Av& av = *m->av_;
  if (int r = avformat_alloc_output_context2(&av.format, nullptr, "mp4", m->partial_.c_str());
      r < 0)
    return AvFail("mp4", r);
  const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
  if (!codec) return Status(StatusCode::kUnsupported, "libavcodec has no libx264 encoder");
  av.stream = avformat_new_stream(av.format, nullptr);
  av.enc = avcodec_alloc_context3(codec);
  av.enc->width = w;
  av.enc->height = h;
  av.enc->pix_fmt = AV_PIX_FMT_YUV420P;
  av.enc->time_base = {1, fps};
  av.enc->framerate = {fps, 1};
  if (av.format->oformat->flags & AVFMT_GLOBALHEADER) av.enc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  av_opt_set(av.enc->priv_data, "preset", "medium", 0);
  av_opt_set(av.enc->priv_data, "crf", std::to_string(crf).c_str(), 0);
  if (int r = avcodec_open2(av.enc, codec, nullptr); r < 0) return AvFail("libx264", r);
  avcodec_parameters_from_context(av.stream->codecpar, av.enc);
  av.stream->time_base = av.enc->time_base;
  if (int r = avio_open(&av.format->pb, m->partial_.c_str(), AVIO_FLAG_WRITE); r < 0)
    return AvFail("cannot write " + m->partial_, r);
  if (int r = avformat_write_header(av.format, nullptr); r < 0) return AvFail("mp4 header", r);
  av.headerWritten = true;
  av.frame = av_frame_alloc();
  av.frame->format = AV_PIX_FMT_YUV420P;
  av.frame->width = w;
  av.frame->height = h;
  if (int r = av_frame_get_buffer(av.frame, 0); r < 0) return AvFail("frame", r);
  av.packet = av_packet_alloc();
  av.toYuv = sws_getContext(w, h, AV_PIX_FMT_RGB24, w, h, AV_PIX_FMT_YUV420P, SWS_BICUBIC, nullptr,
                            nullptr, nullptr);
  return m;
}

Status Mp4Writer::Drain(bool flush) {
  Av& av = *av_;
  while (true) {
    int r = avcodec_receive_packet(av.enc, av.packet);
    if (r == AVERROR(EAGAIN) || (flush && r == AVERROR_EOF)) return Status::Ok();
    if (r < 0) return AvFail("libx264", r);
    av_packet_rescale_ts(av.packet, av.enc->time_base, av.stream->time_base);
    av.packet->stream_index = av.stream->index;
    r = av_interleaved_write_frame(av.format, av.packet);
    if (r < 0) return AvFail("mp4 write", r);
  }
}

Status Mp4Writer::Add(const ibr::Frame& f) {
  if (f.width() < width_ || f.height() < height_)
    return Status(StatusCode::kInvalidArgument, "every frame of a video must have one size");
  Av& av = *av_;
  std::vector<uint8_t> rgb(static_cast<size_t>(width_) * height_ * 3);
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x) {
      const auto& c = f.color[static_cast<size_t>(y) * f.width() + x];
      uint8_t* p = &rgb[(static_cast<size_t>(y) * width_ + x) * 3];
      p[0] = c.r, p[1] = c.g, p[2] = c.b;
    }
  if (int r = av_frame_make_writable(av.frame); r < 0) return AvFail("frame", r);
  const uint8_t* src[1] = {rgb.data()};
  const int stride[1] = {3 * width_};
  sws_scale(av.toYuv, src, stride, 0, height_, av.frame->data, av.frame->linesize);
  av.frame->pts = static_cast<int64_t>(frames_);
  if (int r = avcodec_send_frame(av.enc, av.frame); r < 0) return AvFail("libx264", r);
  ++frames_;
  return Drain(false);
}

Status Mp4Writer::Finish() {
  Av& av = *av_;
  if (int r = avcodec_send_frame(av.enc, nullptr); r < 0) return AvFail("libx264", r);
  IBR_RETURN_IF_ERROR(Drain(true));
  if (int r = av_write_trailer(av.format); r < 0) return AvFail("mp4 trailer", r);
  avio_closep(&av.format->pb);
  std::error_code ec;
  std::filesystem::rename(partial_, file_, ec);
  if (ec) return Status(StatusCode::kIoError, "cannot rename " + partial_ + ": " + ec.message());
  finished_ = true;
  return Status::Ok();
}

}  // namespace app
