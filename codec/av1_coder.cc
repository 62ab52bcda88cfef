#include "codec/av1_coder.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstring>
#include <string>

#include <aom/aom_decoder.h>
#include <aom/aom_encoder.h>
#include <aom/aomcx.h>
#include <aom/aomdx.h>

#include "codec/dav1d_decoder.h"
#include "codec/ycocg_r.h"

namespace codec {

using ibr::Status;
using ibr::StatusCode;

const char* Av1LayoutName(Av1Layout layout) {
  switch (layout) {
    case Av1Layout::kGbr444: return "gbr444";
    case Av1Layout::kYcocg444: return "ycocg444";
    case Av1Layout::kYcocg420: return "ycocg420";
    case Av1Layout::kYcocgR444x10: return "ycocg-r10";
  }
  return "?";
}

bool ParseAv1Layout(const std::string& name, Av1Layout* layout) {
  for (Av1Layout l : {Av1Layout::kGbr444, Av1Layout::kYcocg444, Av1Layout::kYcocg420,
                      Av1Layout::kYcocgR444x10})
    if (name == Av1LayoutName(l)) {
      *layout = l;
      return true;
    }
  return false;
}

namespace {

bool Subsampled(Av1Layout layout) { return layout == Av1Layout::kYcocg420; }
bool TenBit(Av1Layout layout) { return layout == Av1Layout::kYcocgR444x10; }

// RGB into the 10-bit YCoCg-R image (reversible: YCoCgRToRgb gives the same RGB back).
void RgbToYcocgR(std::span<const uint8_t> rgb, aom_image_t* img) {
  const int w = static_cast<int>(img->d_w), h = static_cast<int>(img->d_h);
  tbb::parallel_for(0, h, [&](int y) {
    auto* py = reinterpret_cast<uint16_t*>(img->planes[0] + static_cast<ptrdiff_t>(y) * img->stride[0]);
    auto* pu = reinterpret_cast<uint16_t*>(img->planes[1] + static_cast<ptrdiff_t>(y) * img->stride[1]);
    auto* pv = reinterpret_cast<uint16_t*>(img->planes[2] + static_cast<ptrdiff_t>(y) * img->stride[2]);
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      const int r = rgb[3 * i], g = rgb[3 * i + 1], b = rgb[3 * i + 2];
      const int co = r - b, t = b + (co >> 1), cg = g - t;
      py[x] = static_cast<uint16_t>(4 * (t + (cg >> 1)));
      pu[x] = static_cast<uint16_t>(2 * co + 512), pv[x] = static_cast<uint16_t>(2 * cg + 512);
    }
  });
}

uint8_t Clamp255(int v) { return static_cast<uint8_t>(std::clamp(v, 0, 255)); }

// RGB into an 8-bit image of the layout's format (integer arithmetic only: both sides agree).
void RgbToImage(std::span<const uint8_t> rgb, Av1Layout layout, aom_image_t* img) {
  if (TenBit(layout)) return RgbToYcocgR(rgb, img);
  const int w = static_cast<int>(img->d_w), h = static_cast<int>(img->d_h);
  const bool sub = Subsampled(layout);
  std::vector<int> co, cg;
  if (sub) co.assign(static_cast<size_t>(w) * h, 0), cg.assign(static_cast<size_t>(w) * h, 0);
  for (int y = 0; y < h; ++y) {
    uint8_t* py = img->planes[0] + static_cast<ptrdiff_t>(y) * img->stride[0];
    uint8_t* pu = img->planes[1] + static_cast<ptrdiff_t>(y) * img->stride[1];
    uint8_t* pv = img->planes[2] + static_cast<ptrdiff_t>(y) * img->stride[2];
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      const int r = rgb[3 * i], g = rgb[3 * i + 1], b = rgb[3 * i + 2];
      if (layout == Av1Layout::kGbr444) {
        py[x] = static_cast<uint8_t>(g), pu[x] = static_cast<uint8_t>(b);
        pv[x] = static_cast<uint8_t>(r);
        continue;
      }
      py[x] = static_cast<uint8_t>((r + 2 * g + b + 2) >> 2);
      const int o = ((r - b) >> 1) + 128, q = ((2 * g - r - b) >> 2) + 128;
      if (!sub) {
        pu[x] = static_cast<uint8_t>(o), pv[x] = static_cast<uint8_t>(q);
      } else {
        co[i] = o, cg[i] = q;
      }
    }
  }
  if (!sub) return;
  const int cw = (w + 1) / 2, ch = (h + 1) / 2;
  for (int y = 0; y < ch; ++y)
    for (int x = 0; x < cw; ++x) {
      int so = 0, sq = 0, n = 0;
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          const int sx = 2 * x + dx, sy = 2 * y + dy;
          if (sx >= w || sy >= h) continue;
          so += co[static_cast<size_t>(sy) * w + sx], sq += cg[static_cast<size_t>(sy) * w + sx];
          ++n;
        }
      img->planes[1][static_cast<ptrdiff_t>(y) * img->stride[1] + x] =
          static_cast<uint8_t>((so + n / 2) / n);
      img->planes[2][static_cast<ptrdiff_t>(y) * img->stride[2] + x] =
          static_cast<uint8_t>((sq + n / 2) / n);
    }
}

// An 8-bit or 16-bit plane sample.
int Sample(const aom_image_t* img, int plane, int x, int y) {
  const uint8_t* row = img->planes[plane] + static_cast<ptrdiff_t>(y) * img->stride[plane];
  if (img->fmt & AOM_IMG_FMT_HIGHBITDEPTH) {
    uint16_t v;
    std::memcpy(&v, row + 2 * x, 2);
    return v;
  }
  return row[x];
}

// The 10-bit YCoCg-R image back to RGB, row by row on 16-bit planes (SIMD, codec/ycocg_r.h).
void YcocgRToRgb(const aom_image_t* img, std::vector<uint8_t>* rgb) {
  const int w = static_cast<int>(img->d_w), h = static_cast<int>(img->d_h);
  tbb::parallel_for(0, h, [&](int y) {
    const uint16_t* row[3];
    for (int c = 0; c < 3; ++c)
      row[c] = reinterpret_cast<const uint16_t*>(img->planes[c] +
                                                 static_cast<ptrdiff_t>(y) * img->stride[c]);
    YcocgRRowToRgb(row[0], row[1], row[2], w, rgb->data() + static_cast<size_t>(y) * w * 3);
  });
}

std::vector<uint8_t> ImageToRgb(const aom_image_t* img, Av1Layout layout) {
  const int w = static_cast<int>(img->d_w), h = static_cast<int>(img->d_h);
  const int s = Subsampled(layout) ? 1 : 0;
  std::vector<uint8_t> rgb(static_cast<size_t>(w) * h * 3);
  if (TenBit(layout)) {  // a 10-bit picture: 16-bit samples, whichever decoder made it
    YcocgRToRgb(img, &rgb);
    return rgb;
  }
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      const int a = Sample(img, 0, x, y), u = Sample(img, 1, x >> s, y >> s),
                v = Sample(img, 2, x >> s, y >> s);
      uint8_t* p = &rgb[(static_cast<size_t>(y) * w + x) * 3];
      if (layout == Av1Layout::kGbr444) {
        p[0] = static_cast<uint8_t>(v), p[1] = static_cast<uint8_t>(a);
        p[2] = static_cast<uint8_t>(u);
        continue;
      }
      const int co = u - 128, cg = v - 128;
      p[0] = Clamp255(a + co - cg), p[1] = Clamp255(a + cg), p[2] = Clamp255(a - co - cg);
    }
  });
  return rgb;
}

aom_img_fmt_t Format(Av1Layout layout) {
  if (TenBit(layout)) return AOM_IMG_FMT_I44416;
  return Subsampled(layout) ? AOM_IMG_FMT_I420 : AOM_IMG_FMT_I444;
}
unsigned BitDepth(Av1Layout layout) { return TenBit(layout) ? 10 : 8; }

// Frame t after a key frame (t >= 1) predicts from LAST = frame t - 1 in slot (t + 2) % 3 and
// LAST2 = frame t - 2 in slot (t + 1) % 3, takes the warp (or, without one, frame t - 3) in slot
// t % 3, and refreshes that slot. Until a slot has a buffer of its own (after a key frame all
// share one), it is not referenced: at t = 2 the warp's slot still shares frame 0's buffer with
// LAST2's, so a warp there drops LAST2.
int LastSlot(uint32_t t) { return static_cast<int>((t + 2) % 3); }
int Last2Slot(uint32_t t) { return static_cast<int>((t + 1) % 3); }
int WarpSlot(uint32_t t) { return static_cast<int>(t % 3); }
constexpr int kLast2Ref = 1, kGoldenRef = 3;  // LAST_FRAME 0 .. ALTREF_FRAME 6 (aomcx.h)

// An owned image of the layout's format (8 or 16 bits a sample). `aligned`: its buffer covers
// the frame rounded up to 8 pixels each way (zeroed beyond the frame), as libaom keeps its
// reference buffers: AV1_SET_REFERENCE copies the image's whole width and asserts it equals the
// buffer's (aom_yv12_copy_frame_c), so a warp of a frame whose sides are not multiples of 8
// aborted the process (found by a preview test at 97x97). libaom extends the
// reference's borders from the frame's edge afterwards, so the padding never reaches a pixel.
struct Image {
  aom_image_t img{};
  bool ok = false;
  Image(int w, int h, Av1Layout layout, bool aligned = false) {
    const int aw = aligned ? (w + 7) & ~7 : w, ah = aligned ? (h + 7) & ~7 : h;
    ok = aom_img_alloc(&img, Format(layout), static_cast<unsigned>(aw), static_cast<unsigned>(ah),
                       32) != nullptr;
    if (!ok) return;
    img.bit_depth = BitDepth(layout);
    if (!aligned) return;
    for (int p = 0; p < 3; ++p) {
      const int rows =
          p == 0 ? ah : (ah + static_cast<int>(img.y_chroma_shift)) >> img.y_chroma_shift;
      std::memset(img.planes[p], 0, static_cast<size_t>(img.stride[p]) * rows);
    }
    img.d_w = static_cast<unsigned>(w);
    img.d_h = static_cast<unsigned>(h);
  }
  ~Image() {
    if (ok) aom_img_free(&img);
  }
};

// A libaom encoder in good-quality mode, frames in order (no look-ahead: the warp injected is
// the coded frame's), one thread, one quantizer for every frame (with the
// reference configuration below libaom's constant-quality mode treats frames as golden-frame
// updates and boosts them: measured 55 dB at 10x the bytes), key frames only where asked.
// `monochrome10`: the 10-bit monochrome stream of a plane.
Status OpenEncoder(aom_codec_ctx_t* ctx, int width, int height, int quantizer, int cpuUsed,
                   unsigned profile, bool monochrome10, int lookahead = 0, bool tenBit = false,
                   aom_codec_enc_cfg_t* config = nullptr) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384 || quantizer < 0 ||
      quantizer > 63 || cpuUsed < 0 || cpuUsed > 8)
    return Status(StatusCode::kInvalidArgument,
                  "AV1: image size 1..16384, quantizer 0..63 and speed 0..8");
  aom_codec_iface_t* iface = aom_codec_av1_cx();
  aom_codec_enc_cfg_t cfg;
  if (aom_codec_enc_config_default(iface, &cfg, AOM_USAGE_GOOD_QUALITY) != AOM_CODEC_OK)
    return Status(StatusCode::kInternal, "AV1: no default encoder configuration");
  cfg.g_w = static_cast<unsigned>(width), cfg.g_h = static_cast<unsigned>(height);
  cfg.g_timebase = {1, 30};
  cfg.g_lag_in_frames = 0;
  // One thread: with two (libaom 3.6's row multi-threading, at cpu-used 8), the encoder's
  // reconstruction of a frame predicted from the injected warp was not what its stream decodes
  // to at 12 degrees a frame (LiveSession.TheCompactCodingStaysExactWhenTheCameraTurnsFast);
  // without row multi-threading the second thread bought nothing (docs/benchmarks.md).
  cfg.g_threads = 1;
  cfg.g_profile = profile;
  cfg.rc_end_usage = AOM_Q;
  cfg.rc_min_quantizer = cfg.rc_max_quantizer = static_cast<unsigned>(quantizer);
  if (lookahead > 0) {  // libaom's own structure: its quantizer per frame around the level
    cfg.g_lag_in_frames = static_cast<unsigned>(lookahead);
    cfg.rc_min_quantizer = 0, cfg.rc_max_quantizer = 63;
  }
  cfg.kf_mode = AOM_KF_DISABLED;
  tenBit = tenBit || monochrome10;
  if (tenBit) cfg.g_bit_depth = AOM_BITS_10, cfg.g_input_bit_depth = 10;
  cfg.monochrome = monochrome10;
  if (aom_codec_enc_init(ctx, iface, &cfg, tenBit ? AOM_CODEC_USE_HIGHBITDEPTH : 0) !=
      AOM_CODEC_OK)
    return Status(StatusCode::kInternal, "AV1: encoder init failed");
  if (config) *config = cfg;
  aom_codec_control(ctx, AOME_SET_CPUUSED, cpuUsed);
  aom_codec_control(ctx, AOME_SET_CQ_LEVEL, quantizer);
  aom_codec_control(ctx, AV1E_SET_COLOR_RANGE, AOM_CR_FULL_RANGE);
  return Status::Ok();
}

Status OpenDecoder(aom_codec_ctx_t* ctx, int width, int height) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384)
    return Status(StatusCode::kInvalidArgument, "AV1: image size out of range");
  aom_codec_dec_cfg_t cfg{};
  // Two threads (loop filter and restoration rows): AV1 decoding is exact at any thread count;
  // the encoder keeps one, its bytes must not depend on the machine.
  cfg.threads = 2;
  cfg.w = static_cast<unsigned>(width), cfg.h = static_cast<unsigned>(height);
  cfg.allow_lowbitdepth = 1;  // 8-bit buffers, as the encoder's (the warp is copied into one)
  if (aom_codec_dec_init(ctx, aom_codec_av1_dx(), &cfg, 0) != AOM_CODEC_OK)
    return Status(StatusCode::kInternal, "AV1: decoder init failed");
  return Status::Ok();
}

// The temporal unit the encoder produced for the frame just given.
std::vector<uint8_t> TakeUnit(aom_codec_ctx_t* ctx) {
  std::vector<uint8_t> unit;
  aom_codec_iter_t it = nullptr;
  while (const aom_codec_cx_pkt_t* pkt = aom_codec_get_cx_data(ctx, &it))
    if (pkt->kind == AOM_CODEC_CX_FRAME_PKT) {
      const auto* p = static_cast<const uint8_t*>(pkt->data.frame.buf);
      unit.insert(unit.end(), p, p + pkt->data.frame.sz);
    }
  return unit;
}

}  // namespace

namespace {
// Whether `unit` is a temporal unit at all, and whether it starts with a key frame.
bool PeekUnit(std::span<const uint8_t> unit, bool* key) {
  aom_codec_stream_info_t si{};
  if (unit.empty() ||
      aom_codec_peek_stream_info(aom_codec_av1_dx(), unit.data(), unit.size(), &si) != AOM_CODEC_OK)
    return false;
  *key = si.is_kf != 0;
  return true;
}
}  // namespace

bool Av1IsKeyFrame(std::span<const uint8_t> unit) {
  bool key = false;
  return PeekUnit(unit, &key) && key;
}

struct Av1Encoder::Impl {
  aom_codec_ctx_t ctx{};
  aom_codec_enc_cfg_t cfg{};
  bool open = false;
  Av1Settings settings;
  int width = 0, height = 0;
  uint32_t sinceKey = 0;
  int64_t pts = 0;
  ~Impl() {
    if (open) aom_codec_destroy(&ctx);
  }
};

Av1Encoder::Av1Encoder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Av1Encoder::~Av1Encoder() = default;

ibr::StatusOr<std::unique_ptr<Av1Encoder>> Av1Encoder::Create(int width, int height,
                                                              const Av1Settings& s) {
  auto impl = std::make_unique<Impl>();
  impl->settings = s, impl->width = width, impl->height = height;
  IBR_RETURN_IF_ERROR(OpenEncoder(&impl->ctx, width, height, s.quantizer, s.cpuUsed,
                                  Subsampled(s.layout) ? 0 : 1, false, 0, TenBit(s.layout),
                                  &impl->cfg));
  impl->open = true;
  if (s.layout == Av1Layout::kGbr444)
    aom_codec_control(&impl->ctx, AV1E_SET_MATRIX_COEFFICIENTS, AOM_CICP_MC_IDENTITY);
  return std::unique_ptr<Av1Encoder>(new Av1Encoder(std::move(impl)));
}

Status Av1Encoder::SetQuantizer(int quantizer) {
  Impl& m = *impl_;
  if (quantizer < 0 || quantizer > 63)
    return Status(StatusCode::kInvalidArgument, "AV1: quantizer 0..63");
  if (quantizer == m.settings.quantizer) return Status::Ok();
  m.cfg.rc_min_quantizer = m.cfg.rc_max_quantizer = static_cast<unsigned>(quantizer);
  if (aom_codec_enc_config_set(&m.ctx, &m.cfg) != AOM_CODEC_OK ||
      aom_codec_control(&m.ctx, AOME_SET_CQ_LEVEL, quantizer) != AOM_CODEC_OK)
    return Status(StatusCode::kInternal, "AV1: the quantizer could not be changed");
  m.settings.quantizer = quantizer;
  return Status::Ok();
}

Av1ReferencePlan InOrderPlan(uint32_t t, bool warp) {
  Av1ReferencePlan p;
  for (int i = 0; i < 7; ++i) p.slot[i] = static_cast<int8_t>(LastSlot(t));
  p.slot[kLast2Ref] = static_cast<int8_t>(Last2Slot(t));
  p.slot[kGoldenRef] = static_cast<int8_t>(WarpSlot(t));  // names the slot to refresh in any case
  p.use = 1;
  if (t >= 3 || (t == 2 && !warp)) p.use |= 1 << kLast2Ref;
  if (warp || t >= 3) p.use |= 1 << kGoldenRef;
  p.refresh = static_cast<uint8_t>(1 << WarpSlot(t));
  p.warpSlot = warp ? WarpSlot(t) : -1;
  return p;
}

namespace {

// Writes `warp` (RGB) into reference slot `slot` of an encoder or a decoder context.
bool InjectWarp(aom_codec_ctx_t* ctx, std::span<const uint8_t> warp, int width, int height,
                Av1Layout layout, int slot) {
  Image w(width, height, layout, /*aligned=*/true);
  if (!w.ok) return false;
  RgbToImage(warp, layout, &w.img);
  av1_ref_frame_t ref{};
  ref.idx = slot;
  ref.img = w.img;
  return aom_codec_control(ctx, AV1_SET_REFERENCE, &ref) == AOM_CODEC_OK;
}

bool ValidPlan(const Av1ReferencePlan& p) {
  for (int8_t s : p.slot)
    if (s < 0 || s > 7) return false;
  return (p.use & 0x7f) != 0 && p.warpSlot >= -1 && p.warpSlot <= 7;
}

}  // namespace

ibr::StatusOr<std::vector<uint8_t>> Av1Encoder::Encode(std::span<const uint8_t> rgb,
                                                       std::span<const uint8_t> warp, bool key,
                                                       std::vector<uint8_t>* recon) {
  Impl& m = *impl_;
  if (m.pts == 0) key = true;
  const uint32_t t = key ? 0 : m.sinceKey + 1;
  if (!warp.empty() && (key || !WarpAllowed(t)))
    return Status(StatusCode::kInvalidArgument, "AV1: no warp on a key frame or the next");
  if (!key) return Encode(rgb, warp, InOrderPlan(t, !warp.empty()), recon);
  return EncodeFrame(rgb, warp, nullptr, recon);
}

ibr::StatusOr<std::vector<uint8_t>> Av1Encoder::Encode(std::span<const uint8_t> rgb,
                                                       std::span<const uint8_t> warp,
                                                       const Av1ReferencePlan& plan,
                                                       std::vector<uint8_t>* recon) {
  if (impl_->pts == 0 || !ValidPlan(plan) || warp.empty() != (plan.warpSlot < 0))
    return Status(StatusCode::kInvalidArgument, "AV1: a reference plan that cannot be coded");
  return EncodeFrame(rgb, warp, &plan, recon);
}

ibr::StatusOr<std::vector<uint8_t>> Av1Encoder::EncodeFrame(std::span<const uint8_t> rgb,
                                                            std::span<const uint8_t> warp,
                                                            const Av1ReferencePlan* plan,
                                                            std::vector<uint8_t>* recon) {
  Impl& m = *impl_;
  const size_t bytes = static_cast<size_t>(m.width) * m.height * 3;
  if (rgb.size() != bytes || (!warp.empty() && warp.size() != bytes))
    return Status(StatusCode::kInvalidArgument, "AV1: picture of the wrong size");
  const bool key = plan == nullptr;
  // The first frame is a key frame anyway; forcing it too made libaom 3.6 code the second
  // frame as another key frame (the slot plan would then be off by one).
  const aom_enc_frame_flags_t flags = key && m.pts > 0 ? AOM_EFLAG_FORCE_KF : 0;
  if (plan) {
    aom_svc_ref_frame_config_t rc{};
    for (int i = 0; i < 7; ++i) rc.ref_idx[i] = plan->slot[i], rc.reference[i] = plan->use >> i & 1;
    for (int s = 0; s < 8; ++s) rc.refresh[s] = plan->refresh >> s & 1;
    if (aom_codec_control(&m.ctx, AV1E_SET_SVC_REF_FRAME_CONFIG, &rc) != AOM_CODEC_OK)
      return Status(StatusCode::kInternal, "AV1: reference configuration refused");
    if (!warp.empty() &&
        !InjectWarp(&m.ctx, warp, m.width, m.height, m.settings.layout, plan->warpSlot))
      return Status(StatusCode::kInternal, "AV1: the warp reference was refused");
  }
  Image src(m.width, m.height, m.settings.layout);
  if (!src.ok) return Status(StatusCode::kInternal, "AV1: out of memory");
  RgbToImage(rgb, m.settings.layout, &src.img);
  if (aom_codec_encode(&m.ctx, &src.img, m.pts++, 1, flags) != AOM_CODEC_OK)
    return Status(StatusCode::kInternal, std::string("AV1: encode failed: ") +
                                             aom_codec_error_detail(&m.ctx));
  std::vector<uint8_t> unit = TakeUnit(&m.ctx);
  if (unit.empty()) return Status(StatusCode::kInternal, "AV1: the encoder held the frame back");
  bool coded = false;
  if (!PeekUnit(unit, &coded) || coded != key)
    return Status(StatusCode::kInternal, "AV1: the frame's type is not the one asked for");
  m.sinceKey = key ? 0 : m.sinceKey + 1;
  aom_image_t out{};
  if (aom_codec_control(&m.ctx, AV1_GET_NEW_FRAME_IMAGE, &out) != AOM_CODEC_OK)
    return Status(StatusCode::kInternal, "AV1: no reconstruction");
  if (recon) *recon = ImageToRgb(&out, m.settings.layout);
  return unit;
}

struct Av1LookaheadEncoder::Impl {
  aom_codec_ctx_t ctx{};
  bool open = false;
  Av1Layout layout = Av1Layout::kYcocg444;
  int width = 0, height = 0;
  int64_t pts = 0;
  ~Impl() {
    if (open) aom_codec_destroy(&ctx);
  }
};

Av1LookaheadEncoder::Av1LookaheadEncoder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Av1LookaheadEncoder::~Av1LookaheadEncoder() = default;

ibr::StatusOr<std::unique_ptr<Av1LookaheadEncoder>> Av1LookaheadEncoder::Create(
    int width, int height, const Av1Settings& s, int lookahead) {
  if (lookahead < 1 || lookahead > 48)
    return Status(StatusCode::kInvalidArgument, "AV1: look-ahead of 1..48 frames");
  auto impl = std::make_unique<Impl>();
  impl->layout = s.layout, impl->width = width, impl->height = height;
  IBR_RETURN_IF_ERROR(OpenEncoder(&impl->ctx, width, height, s.quantizer, s.cpuUsed,
                                  Subsampled(s.layout) ? 0 : 1, false, lookahead,
                                  TenBit(s.layout)));
  impl->open = true;
  if (s.layout == Av1Layout::kGbr444)
    aom_codec_control(&impl->ctx, AV1E_SET_MATRIX_COEFFICIENTS, AOM_CICP_MC_IDENTITY);
  return std::unique_ptr<Av1LookaheadEncoder>(new Av1LookaheadEncoder(std::move(impl)));
}

// Every packet libaom has ready: one temporal unit each (hidden alt-ref frames travel inside
// the unit of the next shown frame).
std::vector<std::vector<uint8_t>> Av1LookaheadEncoder::Units() {
  std::vector<std::vector<uint8_t>> units;
  aom_codec_iter_t it = nullptr;
  while (const aom_codec_cx_pkt_t* pkt = aom_codec_get_cx_data(&impl_->ctx, &it))
    if (pkt->kind == AOM_CODEC_CX_FRAME_PKT) {
      const auto* p = static_cast<const uint8_t*>(pkt->data.frame.buf);
      units.emplace_back(p, p + pkt->data.frame.sz);
    }
  return units;
}

ibr::StatusOr<std::vector<std::vector<uint8_t>>> Av1LookaheadEncoder::Push(
    std::span<const uint8_t> rgb) {
  Impl& m = *impl_;
  if (rgb.size() != static_cast<size_t>(m.width) * m.height * 3)
    return Status(StatusCode::kInvalidArgument, "AV1: picture of the wrong size");
  Image src(m.width, m.height, m.layout);
  if (!src.ok) return Status(StatusCode::kInternal, "AV1: out of memory");
  RgbToImage(rgb, m.layout, &src.img);
  if (aom_codec_encode(&m.ctx, &src.img, m.pts++, 1, 0) != AOM_CODEC_OK)
    return Status(StatusCode::kInternal, std::string("AV1: encode failed: ") +
                                             aom_codec_error_detail(&m.ctx));
  return Units();
}

ibr::StatusOr<std::vector<std::vector<uint8_t>>> Av1LookaheadEncoder::Flush() {
  std::vector<std::vector<uint8_t>> all;
  for (int64_t round = 0; round <= impl_->pts; ++round) {  // at most one unit a frame is left
    if (aom_codec_encode(&impl_->ctx, nullptr, 0, 1, 0) != AOM_CODEC_OK)
      return Status(StatusCode::kInternal, std::string("AV1: flush failed: ") +
                                               aom_codec_error_detail(&impl_->ctx));
    std::vector<std::vector<uint8_t>> units = Units();
    if (units.empty()) break;
    for (auto& u : units) all.push_back(std::move(u));
  }
  return all;
}

struct Av1Decoder::Impl {
  aom_codec_ctx_t ctx{};
  bool open = false;
  uint32_t sinceKey = 0;
  Av1Layout layout = Av1Layout::kYcocg444;
  int width = 0, height = 0;
  std::unique_ptr<Dav1dDecoder> dav1d;              // null: libaom alone
  bool dav1dShows = false;                          // dav1d decoded every unit since the key frame
  std::vector<std::vector<uint8_t>> sinceKeyUnits;  // those units, for libaom to catch up
  uint64_t byDav1d = 0;
  ~Impl() {
    if (open) aom_codec_destroy(&ctx);
  }
};

Av1Decoder::Av1Decoder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Av1Decoder::~Av1Decoder() = default;

ibr::StatusOr<std::unique_ptr<Av1Decoder>> Av1Decoder::Create(int width, int height,
                                                              Av1Layout layout,
                                                              Av1DecoderBackend backend) {
  auto impl = std::make_unique<Impl>();
  impl->layout = layout, impl->width = width, impl->height = height;
  IBR_RETURN_IF_ERROR(OpenDecoder(&impl->ctx, width, height));
  impl->open = true;
  if (backend == Av1DecoderBackend::kDav1dUntilWarp) {
    auto dav1d = Dav1dDecoder::Create();
    if (!dav1d.ok()) return dav1d.status();
    impl->dav1d = std::move(dav1d).value();
  }
  return std::unique_ptr<Av1Decoder>(new Av1Decoder(std::move(impl)));
}

ibr::StatusOr<std::vector<uint8_t>> Av1Decoder::Decode(std::span<const uint8_t> unit,
                                                       std::span<const uint8_t> warp) {
  bool key = false;
  if (!PeekUnit(unit, &key)) return Status(StatusCode::kCorrupt, "AV1: not a temporal unit");
  const uint32_t sinceKey = key ? 0 : impl_->sinceKey + 1;
  if (!warp.empty() && sinceKey < 2)
    return Status(StatusCode::kCorrupt, "AV1: a warp on a key frame or the next");
  return DecodeUnit(unit, key, warp, warp.empty() ? -1 : WarpSlot(sinceKey));
}

ibr::StatusOr<std::vector<uint8_t>> Av1Decoder::Decode(std::span<const uint8_t> unit,
                                                       std::span<const uint8_t> warp,
                                                       int warpSlot) {
  bool key = false;
  if (!PeekUnit(unit, &key)) return Status(StatusCode::kCorrupt, "AV1: not a temporal unit");
  return DecodeUnit(unit, key, warp, warpSlot);
}

ibr::StatusOr<std::vector<uint8_t>> Av1Decoder::DecodeUnit(std::span<const uint8_t> unit, bool key,
                                                           std::span<const uint8_t> warp,
                                                           int warpSlot) {
  Impl& m = *impl_;
  if (m.dav1d && warp.empty() && (m.dav1dShows || key)) return DecodeByDav1d(unit, key);
  if (m.dav1dShows) IBR_RETURN_IF_ERROR(CatchUp());
  const size_t bytes = static_cast<size_t>(m.width) * m.height * 3;
  if (!warp.empty()) {
    if (warp.size() != bytes || warpSlot < 0 || warpSlot > 7)
      return Status(StatusCode::kInvalidArgument, "AV1: warp of the wrong size or slot");
    if (!InjectWarp(&m.ctx, warp, m.width, m.height, m.layout, warpSlot))
      return Status(StatusCode::kCorrupt, "AV1: no reference slot for the warp");
  }
  if (aom_codec_decode(&m.ctx, unit.data(), unit.size(), nullptr) != AOM_CODEC_OK)
    return Status(StatusCode::kCorrupt, std::string("AV1: the frame does not decode: ") +
                                            aom_codec_error(&m.ctx));
  aom_codec_iter_t it = nullptr;
  aom_image_t* img = aom_codec_get_frame(&m.ctx, &it);
  if (!img) return Status(StatusCode::kCorrupt, "AV1: the unit holds no frame to show");
  const aom_img_fmt_t want = Format(m.layout);
  if (img->d_w != static_cast<unsigned>(m.width) || img->d_h != static_cast<unsigned>(m.height) ||
      (img->fmt & ~AOM_IMG_FMT_HIGHBITDEPTH) != (want & ~AOM_IMG_FMT_HIGHBITDEPTH) ||
      img->bit_depth != BitDepth(m.layout))
    return Status(StatusCode::kCorrupt, "AV1: the frame's size or format differs from the header's");
  m.sinceKey = key ? 0 : m.sinceKey + 1;
  return ImageToRgb(img, m.layout);
}

ibr::StatusOr<std::vector<uint8_t>> Av1Decoder::DecodeByDav1d(std::span<const uint8_t> unit,
                                                              bool key) {
  Impl& m = *impl_;
  if (key) {
    if (!m.dav1dShows) m.dav1d->Flush();
    m.sinceKeyUnits.clear();
  }
  auto picture = m.dav1d->Decode(unit);
  if (!picture.ok()) return picture.status();
  const Dav1dDecoder::Picture& p = *picture;
  if (p.width != m.width || p.height != m.height ||
      p.bitDepth != static_cast<int>(BitDepth(m.layout)) ||
      !(Subsampled(m.layout) ? p.i420 : p.i444))
    return Status(StatusCode::kCorrupt,
                  "AV1: the frame's size or format differs from the header's");
  m.sinceKeyUnits.emplace_back(unit.begin(), unit.end());
  m.dav1dShows = true;
  ++m.byDav1d;
  m.sinceKey = key ? 0 : m.sinceKey + 1;
  // libaom's image of the same planes, for the one conversion both decoders share.
  aom_image_t img{};
  img.fmt = p.bitDepth > 8 ? AOM_IMG_FMT_I44416 : Format(m.layout);
  img.bit_depth = static_cast<unsigned>(p.bitDepth);
  img.d_w = static_cast<unsigned>(p.width), img.d_h = static_cast<unsigned>(p.height);
  for (int c = 0; c < 3; ++c) {
    img.planes[c] = const_cast<uint8_t*>(p.planes[c]);
    img.stride[c] = static_cast<int>(p.stride[c]);
  }
  return ImageToRgb(&img, m.layout);
}

uint64_t Av1Decoder::FramesByDav1d() const { return impl_->byDav1d; }

Status Av1Decoder::CatchUp() {
  Impl& m = *impl_;
  aom_codec_destroy(&m.ctx);
  m.open = false;
  IBR_RETURN_IF_ERROR(OpenDecoder(&m.ctx, m.width, m.height));
  m.open = true;
  for (const std::vector<uint8_t>& u : m.sinceKeyUnits) {
    if (aom_codec_decode(&m.ctx, u.data(), u.size(), nullptr) != AOM_CODEC_OK)
      return Status(StatusCode::kCorrupt,
                    std::string("AV1: a frame does not decode: ") + aom_codec_error(&m.ctx));
    aom_codec_iter_t it = nullptr;
    while (aom_codec_get_frame(&m.ctx, &it)) {
    }
  }
  m.sinceKeyUnits.clear();
  m.dav1dShows = false;
  return Status::Ok();
}

namespace {

std::vector<uint16_t> PlaneOf(const aom_image_t* img) {
  const int w = static_cast<int>(img->d_w), h = static_cast<int>(img->d_h);
  std::vector<uint16_t> out(static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      out[static_cast<size_t>(y) * w + x] = static_cast<uint16_t>(Sample(img, 0, x, y));
  return out;
}

}  // namespace

struct Av1PlaneEncoder::Impl {
  aom_codec_ctx_t ctx{};
  bool open = false;
  int width = 0, height = 0;
  int64_t pts = 0;
  ~Impl() {
    if (open) aom_codec_destroy(&ctx);
  }
};

Av1PlaneEncoder::Av1PlaneEncoder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Av1PlaneEncoder::~Av1PlaneEncoder() = default;

ibr::StatusOr<std::unique_ptr<Av1PlaneEncoder>> Av1PlaneEncoder::Create(int width, int height,
                                                                        int quantizer,
                                                                        int cpuUsed) {
  auto impl = std::make_unique<Impl>();
  impl->width = width, impl->height = height;
  IBR_RETURN_IF_ERROR(OpenEncoder(&impl->ctx, width, height, quantizer, cpuUsed, 0, true));
  impl->open = true;
  return std::unique_ptr<Av1PlaneEncoder>(new Av1PlaneEncoder(std::move(impl)));
}

ibr::StatusOr<std::vector<uint8_t>> Av1PlaneEncoder::Encode(std::span<const uint16_t> plane,
                                                            std::vector<uint16_t>* recon) {
  Impl& m = *impl_;
  if (plane.size() != static_cast<size_t>(m.width) * m.height)
    return Status(StatusCode::kInvalidArgument, "AV1 depth: plane of the wrong size");
  aom_image_t img{};
  if (!aom_img_alloc(&img, AOM_IMG_FMT_I42016, static_cast<unsigned>(m.width),
                     static_cast<unsigned>(m.height), 32))
    return Status(StatusCode::kInternal, "AV1 depth: out of memory");
  img.bit_depth = 10;
  img.monochrome = 1;
  for (int y = 0; y < m.height; ++y)
    std::memcpy(img.planes[0] + static_cast<ptrdiff_t>(y) * img.stride[0],
                plane.data() + static_cast<size_t>(y) * m.width, 2 * static_cast<size_t>(m.width));
  // Chroma is not coded in a monochrome stream, but the image must not hold garbage.
  for (int p = 1; p < 3; ++p)
    for (unsigned y = 0; y < (img.d_h + 1) / 2; ++y)
      std::memset(img.planes[p] + static_cast<ptrdiff_t>(y) * img.stride[p], 0,
                  static_cast<size_t>(img.stride[p]));
  // The first frame is a key frame by itself (forcing it made libaom 3.6 code two).
  const aom_codec_err_t err = aom_codec_encode(&m.ctx, &img, m.pts, 1, 0);
  ++m.pts;
  aom_img_free(&img);
  if (err != AOM_CODEC_OK)
    return Status(StatusCode::kInternal, std::string("AV1 depth: encode failed: ") +
                                             aom_codec_error_detail(&m.ctx));
  std::vector<uint8_t> unit = TakeUnit(&m.ctx);
  aom_image_t out{};
  if (unit.empty() || aom_codec_control(&m.ctx, AV1_GET_NEW_FRAME_IMAGE, &out) != AOM_CODEC_OK)
    return Status(StatusCode::kInternal, "AV1 depth: no frame or reconstruction");
  if (recon) *recon = PlaneOf(&out);
  return unit;
}

struct Av1PlaneDecoder::Impl {
  aom_codec_ctx_t ctx{};
  bool open = false;
  int width = 0, height = 0;
  ~Impl() {
    if (open) aom_codec_destroy(&ctx);
  }
};

Av1PlaneDecoder::Av1PlaneDecoder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Av1PlaneDecoder::~Av1PlaneDecoder() = default;

ibr::StatusOr<std::unique_ptr<Av1PlaneDecoder>> Av1PlaneDecoder::Create(int width, int height) {
  auto impl = std::make_unique<Impl>();
  impl->width = width, impl->height = height;
  IBR_RETURN_IF_ERROR(OpenDecoder(&impl->ctx, width, height));
  impl->open = true;
  return std::unique_ptr<Av1PlaneDecoder>(new Av1PlaneDecoder(std::move(impl)));
}

ibr::StatusOr<std::vector<uint16_t>> Av1PlaneDecoder::Decode(std::span<const uint8_t> unit) {
  Impl& m = *impl_;
  if (aom_codec_decode(&m.ctx, unit.data(), unit.size(), nullptr) != AOM_CODEC_OK)
    return Status(StatusCode::kCorrupt, std::string("AV1 depth: the plane does not decode: ") +
                                            aom_codec_error(&m.ctx));
  aom_codec_iter_t it = nullptr;
  aom_image_t* img = aom_codec_get_frame(&m.ctx, &it);
  if (!img || img->d_w != static_cast<unsigned>(m.width) ||
      img->d_h != static_cast<unsigned>(m.height) || img->bit_depth != 10 || !img->monochrome)
    return Status(StatusCode::kCorrupt, "AV1 depth: not a 10-bit monochrome plane of the header's size");
  return PlaneOf(img);
}

}  // namespace codec
