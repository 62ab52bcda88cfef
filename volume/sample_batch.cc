#include "volume/sample_batch.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "volume/sample_batch.cc"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace vol {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::CappedTag<float, 8>;
using V = hn::Vec<D>;

// a + t (c - a), as the scalar sample's lerp.
V Lerp(V a, V c, V t) { return hn::Add(a, hn::Mul(t, hn::Sub(c, a))); }

// One lane group's gradient (0.5 times the trilinear blend of central differences), exactly
// as Gradient() in ray_caster.cc orders its operations.
// `c` holds the cell's corners, c[4 z + 2 y + x].
HWY_INLINE void GradientLanes(const SampleBatch& b, size_t l, const V c[8], V fx, V fy, V fz,
                              V g[3]) {
  const D d;
  auto end = [&](int slot, int e) { return hn::Load(d, b.voxel[slot + e] + l); };
  auto C = [&](int x, int y, int z) { return c[4 * z + 2 * y + x]; };
  V dx[2][2], dy[2][2], dz[2][2];
  for (int c1 = 0; c1 < 2; ++c1)
    for (int c0 = 0; c0 < 2; ++c0) {
      // The x line at (y, z) = (c0, c1), the y line at (x, z), the z line at (x, y).
      const int slot = 2 * (2 * c1 + c0);
      dx[c1][c0] = Lerp(hn::Sub(C(1, c0, c1), end(8 + slot, 0)),
                        hn::Sub(end(8 + slot, 1), C(0, c0, c1)), fx);
      dy[c1][c0] = Lerp(hn::Sub(C(c0, 1, c1), end(16 + slot, 0)),
                        hn::Sub(end(16 + slot, 1), C(c0, 0, c1)), fy);
      dz[c1][c0] = Lerp(hn::Sub(C(c0, c1, 1), end(24 + slot, 0)),
                        hn::Sub(end(24 + slot, 1), C(c0, c1, 0)), fz);
    }
  auto bilerp = [](const V v[2][2], V u, V w) {
    return Lerp(Lerp(v[0][0], v[0][1], u), Lerp(v[1][0], v[1][1], u), w);
  };
  const V half = hn::Set(d, 0.5f);
  g[0] = hn::Mul(half, bilerp(dx, fy, fz));
  g[1] = hn::Mul(half, bilerp(dy, fx, fz));
  g[2] = hn::Mul(half, bilerp(dz, fx, fy));
}

// The Phong intensity (no specular) of the world gradient G g, as ShadeSample() computes it.
HWY_INLINE V IntensityLanes(const BatchShading& s, const float light[3], const V g[3]) {
  const D d;
  V w[3];
  for (int r = 0; r < 3; ++r)
    w[r] = hn::Add(
        hn::Add(hn::Mul(hn::Set(d, s.G[3 * r]), g[0]), hn::Mul(hn::Set(d, s.G[3 * r + 1]), g[1])),
        hn::Mul(hn::Set(d, s.G[3 * r + 2]), g[2]));
  const V gmag =
      hn::Sqrt(hn::Add(hn::Add(hn::Mul(w[0], w[0]), hn::Mul(w[1], w[1])), hn::Mul(w[2], w[2])));
  const V inv = hn::Div(hn::Set(d, 1.0f), gmag);
  const V ndl = hn::Abs(hn::Add(hn::Add(hn::Mul(hn::Mul(w[0], inv), hn::Set(d, light[0])),
                                        hn::Mul(hn::Mul(w[1], inv), hn::Set(d, light[1]))),
                                hn::Mul(hn::Mul(w[2], inv), hn::Set(d, light[2]))));
  const V lit = hn::Add(hn::Set(d, s.ambient), hn::Mul(hn::Set(d, s.diffuse), ndl));
  const V flat = hn::Add(hn::Set(d, s.ambient), hn::Set(d, s.diffuse));
  return hn::IfThenElse(hn::Gt(gmag, hn::Zero(d)), lit, flat);
}

// The trilinear value of the eight corners, as Trilinear() blends them.
HWY_INLINE V TrilinearLanes(const V c[8], V fx, V fy, V fz) {
  const V c00 = Lerp(c[0], c[1], fx), c10 = Lerp(c[2], c[3], fx);
  const V c01 = Lerp(c[4], c[5], fx), c11 = Lerp(c[6], c[7], fx);
  return Lerp(Lerp(c00, c10, fy), Lerp(c01, c11, fy), fz);
}

// e[c] = lut[4 bins[l] + c] in lane l, c = 0..7.
HWY_INLINE void EntriesAcrossLanes(const float* lut, const int32_t* bins, V e[8]) {
  const D d;
#if HWY_TARGET != HWY_SCALAR
  if constexpr (hn::MaxLanes(D()) == 8 && sizeof(hn::Vec<D>) == 32) {
    // An 8x8 transpose: pairs of rows interleaved by 32 bits, then by 64, then the halves.
    const hn::Repartition<double, D> dd;
    V r[8], t[8];
    for (int l = 0; l < 8; ++l) r[l] = hn::LoadU(d, lut + 4 * bins[l]);
    for (int p = 0; p < 4; ++p) {
      t[2 * p] = hn::InterleaveLower(d, r[2 * p], r[2 * p + 1]);
      t[2 * p + 1] = hn::InterleaveUpper(d, r[2 * p], r[2 * p + 1]);
    }
    auto lower = [&](V a, V b) {
      return hn::BitCast(d, hn::InterleaveLower(dd, hn::BitCast(dd, a), hn::BitCast(dd, b)));
    };
    auto upper = [&](V a, V b) {
      return hn::BitCast(d, hn::InterleaveUpper(dd, hn::BitCast(dd, a), hn::BitCast(dd, b)));
    };
    // u[c] holds entry c of rows 0-3 (lower 128 bits) and entry c + 4 (upper), v[c] rows 4-7.
    const V u[4] = {lower(t[0], t[2]), upper(t[0], t[2]), lower(t[1], t[3]), upper(t[1], t[3])};
    const V v[4] = {lower(t[4], t[6]), upper(t[4], t[6]), lower(t[5], t[7]), upper(t[5], t[7])};
    for (int c = 0; c < 4; ++c) {
      e[c] = hn::ConcatLowerLower(d, v[c], u[c]);
      e[c + 4] = hn::ConcatUpperUpper(d, v[c], u[c]);
    }
    return;
  }
#endif
  {
    alignas(64) float a[8][SampleBatch::kSize];
    for (size_t l = 0; l < hn::Lanes(d); ++l)
      for (int c = 0; c < 8; ++c) a[c][l] = lut[4 * bins[l] + c];
    for (int c = 0; c < 8; ++c) e[c] = hn::Load(d, a[c]);
  }
}

// LookUp(): std::clamp's selections, the bin truncated, then the table's two entries blended.
HWY_INLINE void LookUpLanes(const BatchShading& s, V v, V* alpha, V rgb[3]) {
  const D d;
  const hn::RebindToSigned<D> di;
  const V top = hn::Set(d, static_cast<float>(s.lutSize - 1));
  V f = hn::Mul(hn::Sub(v, hn::Set(d, s.lutLo)), hn::Set(d, s.lutScale));
  f = hn::IfThenElse(hn::Lt(f, hn::Zero(d)), hn::Zero(d), hn::IfThenElse(hn::Lt(top, f), top, f));
  auto bin = hn::Min(hn::ConvertTo(di, f), hn::Set(di, s.lutSize - 2));
  bin = hn::Max(bin, hn::Zero(di));  // (no NaN reaches here: loading replaces NaN voxels)
  const V fr = hn::Sub(f, hn::ConvertTo(d, bin));
  // Each lane's two entries are 8 neighbouring floats (r, g, b, a of the bin and the next):
  // one load per lane, turned into 8 vectors across the lanes (faster than eight gathers).
  alignas(64) int32_t bins[SampleBatch::kSize];
  hn::Store(bin, di, bins);
  V e[8];
  EntriesAcrossLanes(s.lut, bins, e);
  auto entry = [&](int c) { return Lerp(e[c], e[4 + c], fr); };
  *alpha = entry(3);
  for (int c = 0; c < 3; ++c) rgb[c] = entry(c);
}

alignas(64) constexpr double kLaneIndex[SampleBatch::kSize] = {0, 1, 2, 3, 4, 5, 6, 7};

uint32_t LocateLanes(const BatchRay& r, int64_t first, int count, LatticeBatch* b) {
  const hn::CappedTag<double, SampleBatch::kSize> dd;
  const hn::Rebind<float, decltype(dd)> df;
  const hn::Rebind<int32_t, decltype(dd)> di;
  int32_t* cell[3] = {b->i, b->j, b->k};
  float* fraction[3] = {b->fx, b->fy, b->fz};
  uint32_t interior = 0;
  for (size_t l = 0; l < static_cast<size_t>(count); l += hn::Lanes(dd)) {
    // first + l + lane, exactly (integers below 2^53), from a table: Iota builds its lanes
    // through the stack, which stalls the load that follows.
    const auto k = hn::Add(hn::Set(dd, static_cast<double>(first + static_cast<int64_t>(l))),
                           hn::Load(dd, kLaneIndex));
    const auto t = hn::Mul(k, hn::Set(dd, r.dt));
    hn::Vec<decltype(di)> c[3];
    auto inside = hn::Eq(hn::Zero(di), hn::Zero(di));
    for (int a = 0; a < 3; ++a) {
      auto p = hn::Add(hn::Set(dd, r.o[a]), hn::Mul(t, hn::Set(dd, r.d[a])));
      const auto top = hn::Set(dd, r.top[a]);
      p = hn::IfThenElse(hn::Lt(p, hn::Zero(dd)), hn::Zero(dd),
                         hn::IfThenElse(hn::Lt(top, p), top, p));
      const auto x = hn::DemoteTo(df, p);
      c[a] = hn::ConvertTo(di, x);
      hn::Store(c[a], di, cell[a] + l);
      hn::Store(hn::Sub(x, hn::ConvertTo(df, c[a])), df, fraction[a] + l);
      inside = hn::And(inside,
                       hn::And(hn::Gt(c[a], hn::Zero(di)), hn::Lt(c[a], hn::Set(di, r.n[a] - 2))));
    }
    const auto row = hn::Add(hn::Mul(c[2], hn::Set(di, r.n[1])), c[1]);
    hn::Store(hn::Add(hn::Mul(row, hn::Set(di, r.rowWords)), hn::ShiftRight<6>(c[0])), di,
              b->word + l);
    hn::Store(hn::And(c[0], hn::Set(di, 63)), di, b->bit + l);
    uint8_t bits[8] = {};
    hn::StoreMaskBits(di, inside, bits);
    interior |= static_cast<uint32_t>(bits[0]) << l;
  }
  return interior;
}

// SampleBatch::packed's voxels of one lane group as floats in SampleBatch::voxel.
void UnpackLanes(BatchShading::Packing packing, bool gradient, size_t l, SampleBatch* b) {
  using Packing = BatchShading::Packing;
  const D d;
  const hn::RebindToSigned<D> di;
  // The voxel at `place` (a byte, or a 16-bit half) of a word.
  auto part = [&](int word, int place) {
    const auto w = hn::Load(di, b->packed[word] + l);
    if (packing == Packing::kUInt8)
      return hn::ConvertTo(d, hn::And(hn::ShiftRightSame(w, 8 * place), hn::Set(di, 0xFF)));
    if (packing == Packing::kUInt16)
      return hn::ConvertTo(d, hn::And(hn::ShiftRightSame(w, 16 * place), hn::Set(di, 0xFFFF)));
    return hn::ConvertTo(d,
                         place ? hn::ShiftRight<16>(w) : hn::ShiftRight<16>(hn::ShiftLeft<16>(w)));
  };
  const bool bytes = packing == Packing::kUInt8;
  // x = -1..2 on the x line at (y, z) = w; x = 0, 1 on the line end `word`.
  auto line = [&](int w, int x) {
    return bytes ? part(w, x + 1) : part(2 * w + (x + 1) / 2, (x + 1) % 2);
  };
  auto end = [&](int word, int x) { return bytes ? part(word, x + 1) : part(word + 4, x); };
  for (int c = 0; c < 8; ++c) hn::Store(line(c >> 1, c & 1), d, b->voxel[c] + l);
  if (!gradient) return;
  for (int u = 0; u < 2; ++u)
    for (int w = 0; w < 2; ++w) {
      const int slot = 2 * (2 * u + w);
      hn::Store(line(2 * u + w, -1), d, b->voxel[8 + slot] + l);
      hn::Store(line(2 * u + w, 2), d, b->voxel[9 + slot] + l);
      hn::Store(end(4 + 2 * u, w), d, b->voxel[16 + slot] + l);
      hn::Store(end(5 + 2 * u, w), d, b->voxel[17 + slot] + l);
      hn::Store(end(8 + 2 * u, w), d, b->voxel[24 + slot] + l);
      hn::Store(end(9 + 2 * u, w), d, b->voxel[25 + slot] + l);
    }
}

void ShadeLanes(const BatchShading& s, const float* light, int count, SampleBatch* b) {
  const D d;
  for (size_t l = 0; l < static_cast<size_t>(count); l += hn::Lanes(d)) {
    if (s.packing != BatchShading::Packing::kNone) UnpackLanes(s.packing, s.gradient, l, b);
    const V fx = hn::Load(d, b->fx + l), fy = hn::Load(d, b->fy + l), fz = hn::Load(d, b->fz + l);
    V corner[8], alpha, rgb[3];
    for (int c = 0; c < 8; ++c) corner[c] = hn::Load(d, b->voxel[c] + l);
    LookUpLanes(s, TrilinearLanes(corner, fx, fy, fz), &alpha, rgb);
    hn::Store(alpha, d, b->alpha + l);
    if (s.gradient) {
      V g[3];
      GradientLanes(*b, l, corner, fx, fy, fz, g);
      const V intensity = IntensityLanes(s, light, g);
      for (V& c : rgb) c = hn::Add(hn::Mul(c, intensity), hn::Zero(d));
    }
    hn::Store(rgb[0], d, b->r + l);
    hn::Store(rgb[1], d, b->g + l);
    hn::Store(rgb[2], d, b->b + l);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace vol
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vol {

HWY_EXPORT(ShadeLanes);
HWY_EXPORT(LocateLanes);

uint32_t LocateSampleBatch(const BatchRay& ray, int64_t first, int count, LatticeBatch* batch) {
  return HWY_DYNAMIC_DISPATCH(LocateLanes)(ray, first, count, batch);
}

void ShadeSampleBatch(const BatchShading& s, const float light[3], int count, SampleBatch* b) {
  HWY_DYNAMIC_DISPATCH(ShadeLanes)(s, light, count, b);
}

}  // namespace vol
#endif
