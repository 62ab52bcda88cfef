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
HWY_INLINE V IntensityLanes(const BatchShading& s, const V g[3]) {
  const D d;
  V w[3];
  for (int r = 0; r < 3; ++r)
    w[r] = hn::Add(
        hn::Add(hn::Mul(hn::Set(d, s.G[3 * r]), g[0]), hn::Mul(hn::Set(d, s.G[3 * r + 1]), g[1])),
        hn::Mul(hn::Set(d, s.G[3 * r + 2]), g[2]));
  const V gmag =
      hn::Sqrt(hn::Add(hn::Add(hn::Mul(w[0], w[0]), hn::Mul(w[1], w[1])), hn::Mul(w[2], w[2])));
  const V inv = hn::Div(hn::Set(d, 1.0f), gmag);
  const V ndl = hn::Abs(hn::Add(hn::Add(hn::Mul(hn::Mul(w[0], inv), hn::Set(d, s.Lx)),
                                        hn::Mul(hn::Mul(w[1], inv), hn::Set(d, s.Ly))),
                                hn::Mul(hn::Mul(w[2], inv), hn::Set(d, s.Lz))));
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
  // Each lane's two entries are 8 neighbouring floats: copied lane by lane (faster than eight
  // gathers), then blended across lanes.
  alignas(64) int32_t bins[SampleBatch::kSize];
  alignas(64) float e[8][SampleBatch::kSize];
  hn::Store(bin, di, bins);
  for (size_t l = 0; l < hn::Lanes(d); ++l) {
    const float* src = s.lut + 4 * bins[l];
    for (int c = 0; c < 8; ++c) e[c][l] = src[c];
  }
  auto entry = [&](int c) { return Lerp(hn::Load(d, e[c]), hn::Load(d, e[4 + c]), fr); };
  *alpha = entry(3);
  for (int c = 0; c < 3; ++c) rgb[c] = entry(c);
}

void LocateLanes(const BatchRay& r, int64_t first, int count, SampleBatch* b) {
  const hn::CappedTag<double, SampleBatch::kSize> dd;
  const hn::Rebind<int64_t, decltype(dd)> dl;
  const hn::Rebind<float, decltype(dd)> df;
  const hn::Rebind<int32_t, decltype(dd)> di;
  int32_t* cell[3] = {b->i, b->j, b->k};
  float* fraction[3] = {b->fx, b->fy, b->fz};
  for (size_t l = 0; l < static_cast<size_t>(count); l += hn::Lanes(dd)) {
    const auto t = hn::Mul(hn::ConvertTo(dd, hn::Iota(dl, first + static_cast<int64_t>(l))),
                           hn::Set(dd, r.dt));
    for (int a = 0; a < 3; ++a) {
      auto p = hn::Add(hn::Set(dd, r.o[a]), hn::Mul(t, hn::Set(dd, r.d[a])));
      const auto top = hn::Set(dd, r.top[a]);
      p = hn::IfThenElse(hn::Lt(p, hn::Zero(dd)), hn::Zero(dd),
                         hn::IfThenElse(hn::Lt(top, p), top, p));
      const auto x = hn::DemoteTo(df, p);
      const auto c = hn::ConvertTo(di, x);
      hn::Store(c, di, cell[a] + l);
      hn::Store(hn::Sub(x, hn::ConvertTo(df, c)), df, fraction[a] + l);
    }
  }
}

void ShadeLanes(const BatchShading& s, int count, SampleBatch* b) {
  const D d;
  for (size_t l = 0; l < static_cast<size_t>(count); l += hn::Lanes(d)) {
    const V fx = hn::Load(d, b->fx + l), fy = hn::Load(d, b->fy + l), fz = hn::Load(d, b->fz + l);
    V corner[8], alpha, rgb[3];
    for (int c = 0; c < 8; ++c) corner[c] = hn::Load(d, b->voxel[c] + l);
    LookUpLanes(s, TrilinearLanes(corner, fx, fy, fz), &alpha, rgb);
    hn::Store(alpha, d, b->alpha + l);
    if (s.gradient) {
      V g[3];
      GradientLanes(*b, l, corner, fx, fy, fz, g);
      const V intensity = IntensityLanes(s, g);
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

void LocateSampleBatch(const BatchRay& ray, int64_t first, int count, SampleBatch* batch) {
  HWY_DYNAMIC_DISPATCH(LocateLanes)(ray, first, count, batch);
}

void ShadeSampleBatch(const BatchShading& s, int count, SampleBatch* b) {
  HWY_DYNAMIC_DISPATCH(ShadeLanes)(s, count, b);
}

}  // namespace vol
#endif
