#include "codec/ycocg_r.h"

#include <algorithm>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "codec/ycocg_r.cc"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace codec {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D16 = hn::ScalableTag<int16_t>;
using V16 = hn::Vec<D16>;

// (v - offset) / 2^shift rounded half away from zero, as the encoder scaled it.
template <int kShift>
V16 Unscale(V16 v, int16_t offset) {
  const D16 d;
  const V16 x = hn::Sub(v, hn::Set(d, offset));
  const V16 m = hn::ShiftRight<kShift>(hn::Add(hn::Abs(x), hn::Set(d, int16_t{1 << (kShift - 1)})));
  return hn::IfNegativeThenElse(x, hn::Neg(m), m);
}

void RowLanes(const uint16_t* y, const uint16_t* co, const uint16_t* cg, int width, uint8_t* rgb) {
  const D16 d;
  const hn::Rebind<uint8_t, D16> d8;
  const int n = static_cast<int>(hn::Lanes(d));
  int x = 0;
  for (; x + n <= width; x += n) {
    const auto load = [&](const uint16_t* p) {
      return hn::BitCast(d, hn::LoadU(hn::RebindToUnsigned<D16>(), p + x));
    };
    const V16 yy = Unscale<2>(load(y), 0), o = Unscale<1>(load(co), 512),
              q = Unscale<1>(load(cg), 512);
    const V16 t = hn::Sub(yy, hn::ShiftRight<1>(q)), g = hn::Add(q, t);
    const V16 b = hn::Sub(t, hn::ShiftRight<1>(o)), r = hn::Add(b, o);
    hn::StoreInterleaved3(hn::DemoteTo(d8, r), hn::DemoteTo(d8, g), hn::DemoteTo(d8, b), d8,
                          rgb + 3 * x);
  }
  for (; x < width; ++x) YcocgRPixelToRgb(y[x], co[x], cg[x], rgb + 3 * x);
}

}  // namespace HWY_NAMESPACE
}  // namespace codec
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace codec {

namespace {
int Unscale(int v, int offset, int scale) {
  const int d = v - offset;
  return d >= 0 ? (d + scale / 2) / scale : -((-d + scale / 2) / scale);
}
uint8_t Clamp255(int v) { return static_cast<uint8_t>(std::clamp(v, 0, 255)); }
}  // namespace

void YcocgRPixelToRgb(int y, int co, int cg, uint8_t* rgb) {
  const int yy = Unscale(y, 0, 4), o = Unscale(co, 512, 2), q = Unscale(cg, 512, 2);
  const int t = yy - (q >> 1), g = q + t, b = t - (o >> 1);
  rgb[0] = Clamp255(b + o), rgb[1] = Clamp255(g), rgb[2] = Clamp255(b);
}

HWY_EXPORT(RowLanes);

void YcocgRRowToRgb(const uint16_t* y, const uint16_t* co, const uint16_t* cg, int width,
                    uint8_t* rgb) {
  HWY_DYNAMIC_DISPATCH(RowLanes)(y, co, cg, width, rgb);
}

}  // namespace codec
#endif
