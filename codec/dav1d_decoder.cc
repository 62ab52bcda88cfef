#include "codec/dav1d_decoder.h"

#include <cerrno>
#include <cstring>
#include <string>

#include <dav1d/dav1d.h>

namespace codec {

using ibr::Status;
using ibr::StatusCode;

struct Dav1dDecoder::Impl {
  Dav1dContext* ctx = nullptr;
  Dav1dPicture shown{};
  bool holding = false;
  bool Take(int* status);
  void Release() {
    if (holding) dav1d_picture_unref(&shown);
    holding = false;
  }
  ~Impl() {
    Release();
    if (ctx) dav1d_close(&ctx);
  }
};

Dav1dDecoder::Dav1dDecoder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Dav1dDecoder::~Dav1dDecoder() = default;

ibr::StatusOr<std::unique_ptr<Dav1dDecoder>> Dav1dDecoder::Create() {
  Dav1dSettings s;
  dav1d_default_settings(&s);
  // One thread: at 512x512 with a frame delay of 1, two threads decoded the 120-frame orbit in
  // 682-761 ms against 626-630 (ibrac-decode, docs/benchmarks.md); exact at any count.
  s.n_threads = 1;
  s.max_frame_delay = 1;        // each unit's frame out before the next unit goes in
  s.logger.callback = nullptr;  // errors come back as one line (Status), not on stderr
  auto impl = std::make_unique<Impl>();
  if (dav1d_open(&impl->ctx, &s) != 0) return Status(StatusCode::kInternal, "dav1d: open failed");
  return std::unique_ptr<Dav1dDecoder>(new Dav1dDecoder(std::move(impl)));
}

void Dav1dDecoder::Flush() {
  impl_->Release();
  dav1d_flush(impl_->ctx);
}

// Takes a picture dav1d has ready: the unit's first is kept, any later one dropped. False on an
// error other than "none ready".
bool Dav1dDecoder::Impl::Take(int* status) {
  Dav1dPicture pic{};
  *status = dav1d_get_picture(ctx, &pic);
  if (*status == 0) {
    if (holding) {
      dav1d_picture_unref(&pic);
    } else {
      shown = pic;
      holding = true;
    }
  }
  return *status == 0 || *status == DAV1D_ERR(EAGAIN);
}

ibr::StatusOr<Dav1dDecoder::Picture> Dav1dDecoder::Decode(std::span<const uint8_t> unit) {
  Impl& m = *impl_;
  m.Release();
  Dav1dData data{};
  uint8_t* buf = dav1d_data_create(&data, unit.size());
  if (!buf) return Status(StatusCode::kInternal, "dav1d: out of memory");
  std::memcpy(buf, unit.data(), unit.size());
  const Status corrupt(StatusCode::kCorrupt, "AV1: the frame does not decode (dav1d)");
  int got = 0;
  while (data.sz > 0) {  // the whole unit in, each frame out as it is ready
    const int sent = dav1d_send_data(m.ctx, &data);
    const bool refused = sent < 0 && sent != DAV1D_ERR(EAGAIN);
    if (refused || !m.Take(&got) || (sent != 0 && got != 0)) {
      dav1d_data_unref(&data);
      return corrupt;
    }
  }
  do {  // with a frame delay of 1 the last frame is ready once its data is in
    if (!m.Take(&got)) return corrupt;
  } while (got == 0);
  if (!m.holding) return Status(StatusCode::kCorrupt, "AV1: the unit holds no frame to show");
  Picture p;
  p.width = m.shown.p.w, p.height = m.shown.p.h, p.bitDepth = m.shown.p.bpc;
  p.i444 = m.shown.p.layout == DAV1D_PIXEL_LAYOUT_I444;
  p.i420 = m.shown.p.layout == DAV1D_PIXEL_LAYOUT_I420;
  for (int c = 0; c < 3; ++c) {
    p.planes[c] = static_cast<const uint8_t*>(m.shown.data[c]);
    p.stride[c] = m.shown.stride[c == 0 ? 0 : 1];
  }
  return p;
}

}  // namespace codec
