#include "volume/ray_caster.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include <tbb/blocked_range.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include "volume/sample_batch.h"

namespace vol {

using ibr::Frame;
using ibr::Rgba8;
using ibr::Status;
using ibr::StatusCode;

ibr::StatusOr<std::unique_ptr<RayCaster>> RayCaster::Create(
    const Volume& volume, const TransferFunction& tf, const RenderSettings& s,
    std::shared_ptr<const SurfaceTracer> surfaces) {
  IBR_RETURN_IF_ERROR(ValidateTransferFunction(tf));
  if (!(s.sampleDistance >= 0) || !std::isfinite(s.sampleDistance))
    return Status(StatusCode::kInvalidArgument, "sample distance must be >= 0");
  if (!(s.depthOpacity > 0 && s.depthOpacity <= 1) ||
      !(s.terminationOpacity > 0 && s.terminationOpacity <= 1))
    return Status(StatusCode::kInvalidArgument, "opacity thresholds must be in (0, 1]");
  if (!(Length(s.sceneLight) > 0) || !std::isfinite(Length(s.sceneLight)))
    return Status(StatusCode::kInvalidArgument, "scene light direction must be non-zero");
  if (surfaces && surfaces->meshes().size() > 65535)
    return Status(StatusCode::kInvalidArgument, "at most 65535 surfaces");
  auto caster = std::unique_ptr<RayCaster>(new RayCaster(volume, tf, s));
  if (surfaces) {
    // Padded: R_I starts a walk where its ray enters these bounds, and a box-shaped mesh's
    // faces lie on its own bounding box (the walk would start on the surface: measured 6.4 %
    // possible hits "behind at the first pixel" on a mesh-only notch, 0 with the margin).
    const Box3 b = surfaces->Bounds();
    const double margin = 0.02 * b.Radius() + caster->sampleDistance_;
    const Vec3 pad(margin, margin, margin);
    caster->visibleBounds_.Extend(b.lo - pad), caster->visibleBounds_.Extend(b.hi + pad);
    caster->surfaces_ = std::move(surfaces);
  }
  return caster;
}

namespace {

// Whether batches take a non-empty macro cell's samples: skipping on, and a sample path they
// cover (no gradient opacity, no specular term), and 32-bit occupancy word indices.
bool BatchesApply(const RenderSettings& s, const TransferFunction& tf,
                  const VoxelOccupancy& occupancy) {
  return s.sampleBatches && s.emptySpaceSkipping && tf.gradientOpacity.empty() &&
         !(tf.shading.enabled && tf.shading.specular > 0) &&
         occupancy.ByteSize() / sizeof(uint64_t) < (size_t{1} << 31);
}

// What every batch shares, as the one-at-a-time sample has it (RayShading's floats).
BatchShading MakeBatchShading(const TransferFunction& tf, const RayCaster::Lut& lut, const Mat3& G,
                              ScalarType type) {
  using P = BatchShading::Packing;
  BatchShading b;
  b.lut = lut.rgba.data();
  b.lutSize = RayCaster::Lut::kSize;
  b.lutLo = lut.lo, b.lutScale = lut.scale;
  b.gradient = tf.shading.enabled || !tf.gradientOpacity.empty();
  b.packing = type == ScalarType::kUInt8    ? P::kUInt8
              : type == ScalarType::kInt16  ? P::kInt16
              : type == ScalarType::kUInt16 ? P::kUInt16
                                            : P::kNone;
  b.ambient = static_cast<float>(tf.shading.ambient);
  b.diffuse = static_cast<float>(tf.shading.diffuse);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) b.G[3 * r + c] = static_cast<float>(G.m[r][c]);
  return b;
}

// The world box around the sample extents of the non-empty cells (cellLeap 0); empty if none.
Box3 VisibleBounds(const MacroCellGrid& grid, const std::vector<uint8_t>& cellLeap,
                   const Affine3& worldFromVoxel) {
  const auto& cells = grid.cells();
  int lo[3] = {cells[0], cells[1], cells[2]}, hi[3] = {-1, -1, -1};
  for (int cz = 0; cz < cells[2]; ++cz)
    for (int cy = 0; cy < cells[1]; ++cy)
      for (int cx = 0; cx < cells[0]; ++cx)
        if (cellLeap[(static_cast<size_t>(cz) * cells[1] + cy) * cells[0] + cx] == 0) {
          const int c[3] = {cx, cy, cz};
          for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], c[a]);
            hi[a] = std::max(hi[a], c[a]);
          }
        }
  Box3 bounds;
  if (hi[0] < 0) return bounds;
  Vec3 vlo, vhi;
  for (int a = 0; a < 3; ++a) vlo[a] = grid.CellLo(lo[a]), vhi[a] = grid.CellHi(a, hi[a]);
  for (int corner = 0; corner < 8; ++corner)
    bounds.Extend(worldFromVoxel(
        Vec3(corner & 1 ? vhi.x : vlo.x, corner & 2 ? vhi.y : vlo.y, corner & 4 ? vhi.z : vlo.z)));
  return bounds;
}

}  // namespace

RayCaster::RayCaster(const Volume& volume, const TransferFunction& tf, const RenderSettings& s)
    : volume_(volume),
      tf_(tf.Resolved(volume.minValue(), volume.maxValue())),
      settings_(s),
      grid_(volume) {
  const auto& g = volume.geometry();
  double minSpacing = std::min({g.spacing.x, g.spacing.y, g.spacing.z});
  sampleDistance_ = s.sampleDistance > 0 ? s.sampleDistance : 0.5 * minSpacing;
  // Keep at most ~1e5 samples across the volume diagonal, whatever the user asked for.
  sampleDistance_ = std::max(sampleDistance_, 2 * g.WorldBounds().Radius() * 1e-5);
  settings_.sampleDistance = sampleDistance_;
  settings_.sceneLight = ibr::Normalize(s.sceneLight);
  voxelFromWorld_ = g.VoxelFromWorld();
  // d value / d world = (d voxel / d world)^T (d value / d voxel): the voxel-from-world
  // matrix transposed, which is direction * diag(1 / spacing) on an orthonormal grid (computed
  // so there, as before) and corrects the gradient on a sheared one (a gantry tilt).
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      worldGradientFromVoxelGradient_.m[r][c] = g.direction.m[r][c] / g.spacing[c];
  if (g.ShearDegrees() > 1e-6)
    worldGradientFromVoxelGradient_ = voxelFromWorld_.linear.Transposed();

  // Lookup table over the data range with step-corrected opacity.
  lut_.lo = static_cast<float>(volume.minValue());
  double span = volume.maxValue() - volume.minValue();
  lut_.scale = span > 0 ? static_cast<float>((Lut::kSize - 1) / span) : 0.0f;
  lut_.rgba.resize(4 * Lut::kSize);
  const double exponent = sampleDistance_ / tf_.opacityUnitDistance;
  for (int i = 0; i < Lut::kSize; ++i) {
    double v = volume.minValue() + (span > 0 ? span * i / (Lut::kSize - 1) : 0.0);
    double rgb[3];
    EvalColor(tf_.color, v, rgb);
    double a = std::clamp(EvalOpacity(tf_.opacity, v), 0.0, 1.0);
    double corrected = a >= 1.0 ? 1.0 : 1.0 - std::pow(1.0 - a, exponent);
    for (int c = 0; c < 3; ++c) lut_.rgba[4 * i + c] = static_cast<float>(rgb[c]);
    lut_.rgba[4 * i + 3] = static_cast<float>(corrected);
  }

  // A cell is empty when every lookup-table bin its [min, max] can reach has zero opacity, so
  // skipping it changes no result bit; the same test per voxel cell gives the occupancy bits.
  VisibleBins bins{lut_.lo, lut_.scale, std::vector<uint32_t>(Lut::kSize + 1, 0)};
  for (int b = 0; b < Lut::kSize; ++b)
    bins.prefix[b + 1] = bins.prefix[b] + (lut_.rgba[4 * b + 3] != 0.0f);
  std::vector<uint8_t> emptyCell(grid_.CellCount(), 0);
  for (size_t c = 0; c < grid_.CellCount(); ++c)
    emptyCell[c] = !bins.CanBeVisible(grid_.Min(c), grid_.Max(c));
  if (s.emptySpaceSkipping) occupancy_ = VoxelOccupancy(volume, grid_, emptyCell, bins);
  batched_ = BatchesApply(s, tf_, occupancy_);
  batchShading_ = MakeBatchShading(tf_, lut_, worldGradientFromVoxelGradient_, volume.type());
  cellLeap_ = EmptyCellDistances(grid_.cells(), emptyCell);
  if (s.emptySpaceSkipping && s.entryDepths)
    entryDepths_ = std::make_unique<EntryDepths>(grid_, cellLeap_, g.WorldFromVoxel());
  // The visible bounds: the world box around every non-empty cell's sample extent. Outside it
  // R_M shows nothing, so R_I may treat it as the scene's bounding volume.
  visibleBounds_ = VisibleBounds(grid_, cellLeap_, g.WorldFromVoxel());
}

size_t RayCaster::AccelerationBytes() const {
  return grid_.ByteSize() + cellLeap_.size() + occupancy_.ByteSize() +
         lut_.rgba.size() * sizeof(float) + (entryDepths_ ? entryDepths_->ByteSize() : 0);
}

namespace {

struct Sampler {
  int n[3];
  size_t sy, sz;
};

// Where a sample falls: its voxel cell (the floor of its clamped coordinate) and the fractions.
struct Located {
  int i, j, k;
  float fx, fy, fz;
};

inline Located Locate(const Sampler& s, double px, double py, double pz) {
  float x = static_cast<float>(std::clamp(px, 0.0, static_cast<double>(s.n[0] - 1)));
  float y = static_cast<float>(std::clamp(py, 0.0, static_cast<double>(s.n[1] - 1)));
  float z = static_cast<float>(std::clamp(pz, 0.0, static_cast<double>(s.n[2] - 1)));
  int i = static_cast<int>(x), j = static_cast<int>(y), k = static_cast<int>(z);
  return {i, j, k, x - i, y - j, z - k};
}

template <typename T>
inline float Trilinear(const T* data, const Sampler& s, const Located& at) {
  const int i = at.i, j = at.j, k = at.k;
  const float fx = at.fx, fy = at.fy, fz = at.fz;
  size_t ox = i < s.n[0] - 1 ? 1 : 0;
  size_t oy = j < s.n[1] - 1 ? s.sy : 0;
  size_t oz = k < s.n[2] - 1 ? s.sz : 0;
  const T* p = data + static_cast<size_t>(k) * s.sz + static_cast<size_t>(j) * s.sy + i;
  float c00 = p[0] + fx * (static_cast<float>(p[ox]) - p[0]);
  float c10 = p[oy] + fx * (static_cast<float>(p[oy + ox]) - p[oy]);
  float c01 = p[oz] + fx * (static_cast<float>(p[oz + ox]) - p[oz]);
  float c11 = p[oz + oy] + fx * (static_cast<float>(p[oz + oy + ox]) - p[oz + oy]);
  float c0 = c00 + fy * (c10 - c00);
  float c1 = c01 + fy * (c11 - c01);
  return c0 + fz * (c1 - c0);
}

template <typename T>
inline float Trilinear(const T* data, const Sampler& s, double px, double py, double pz) {
  return Trilinear(data, s, Locate(s, px, py, pz));
}

// Gradient (in voxel units) of the trilinear field at p, by central differences one voxel
// apart. Central differences commute with trilinear interpolation, so it equals the trilinear
// interpolation of per-voxel differences: in the interior one pass over 32 voxels replaces six
// separate trilinear samples.
template <typename T>
inline void Gradient(const T* data, const Sampler& s, double px, double py, double pz, float g[3]) {
  float x = static_cast<float>(std::clamp(px, 0.0, static_cast<double>(s.n[0] - 1)));
  float y = static_cast<float>(std::clamp(py, 0.0, static_cast<double>(s.n[1] - 1)));
  float z = static_cast<float>(std::clamp(pz, 0.0, static_cast<double>(s.n[2] - 1)));
  int i = static_cast<int>(x), j = static_cast<int>(y), k = static_cast<int>(z);
  if (i < 1 || j < 1 || k < 1 || i + 2 > s.n[0] - 1 || j + 2 > s.n[1] - 1 || k + 2 > s.n[2] - 1) {
    g[0] = 0.5f * (Trilinear(data, s, px + 1, py, pz) - Trilinear(data, s, px - 1, py, pz));
    g[1] = 0.5f * (Trilinear(data, s, px, py + 1, pz) - Trilinear(data, s, px, py - 1, pz));
    g[2] = 0.5f * (Trilinear(data, s, px, py, pz + 1) - Trilinear(data, s, px, py, pz - 1));
    return;
  }
  const float fx = x - i, fy = y - j, fz = z - k;
  const ptrdiff_t sy = static_cast<ptrdiff_t>(s.sy), sz = static_cast<ptrdiff_t>(s.sz);
  const T* b = data + k * sz + j * sy + i;
  auto V = [&](int dx, int dy, int dz) -> float { return b[dz * sz + dy * sy + dx]; };
  auto lerp = [](float a, float c, float t) { return a + t * (c - a); };
  auto bilerp = [&](float v00, float v10, float v01, float v11, float u, float w) {
    return lerp(lerp(v00, v10, u), lerp(v01, v11, u), w);
  };
  float dx[2][2], dy[2][2], dz[2][2];
  for (int c1 = 0; c1 < 2; ++c1)
    for (int c0 = 0; c0 < 2; ++c0) {
      // x differences on the (y, z) = (c0, c1) line, lerped by fx.
      dx[c1][c0] = lerp(V(1, c0, c1) - V(-1, c0, c1), V(2, c0, c1) - V(0, c0, c1), fx);
      // y differences on the (x, z) = (c0, c1) line, lerped by fy.
      dy[c1][c0] = lerp(V(c0, 1, c1) - V(c0, -1, c1), V(c0, 2, c1) - V(c0, 0, c1), fy);
      // z differences on the (x, y) = (c0, c1) line, lerped by fz.
      dz[c1][c0] = lerp(V(c0, c1, 1) - V(c0, c1, -1), V(c0, c1, 2) - V(c0, c1, 0), fz);
    }
  g[0] = 0.5f * bilerp(dx[0][0], dx[0][1], dx[1][0], dx[1][1], fy, fz);
  g[1] = 0.5f * bilerp(dy[0][0], dy[0][1], dy[1][0], dy[1][1], fx, fz);
  g[2] = 0.5f * bilerp(dz[0][0], dz[0][1], dz[1][0], dz[1][1], fx, fy);
}

inline uint8_t ToByte(float v) {
  float s = v * 255.0f + 0.5f;
  if (!(s > 0.0f)) return 0;
  if (s >= 255.0f) return 255;
  return static_cast<uint8_t>(s);
}

}  // namespace

ibr::Rgba8 RayCaster::background() const {
  const Vec3& bg = settings_.background;
  return {ToByte(static_cast<float>(bg.x)), ToByte(static_cast<float>(bg.y)),
          ToByte(static_cast<float>(bg.z)), 0};
}

namespace {

// Clips the ray o + t d (voxel space, t the camera depth) to the grid's box [-0.5, n - 0.5] and
// to the front of the camera; false when nothing is left.
bool ClipToGrid(const Vec3& o, const Vec3& d, const std::array<int, 3>& dims, double* t0,
                double* t1) {
  *t0 = 0.0;
  *t1 = 1e300;
  for (int a = 0; a < 3; ++a) {
    double lo = -0.5, hi = dims[a] - 0.5;
    if (d[a] == 0.0) {
      if (o[a] < lo || o[a] > hi) *t1 = -1;
      continue;
    }
    double ta = (lo - o[a]) / d[a], tb = (hi - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    *t0 = std::max(*t0, ta);
    *t1 = std::min(*t1, tb);
  }
  return *t0 < *t1;
}

// What a ray's samples share for shading (floats, as the samples use them): the light and
// half-way vectors, the Phong terms, the world-from-voxel gradient matrix.
struct RayShading {
  float L[3], Hx, Hy, Hz;
  float ambient, diffuse, specular, specularPower;
  float G00, G01, G02, G10, G11, G12, G20, G21, G22;
  bool shade;
  const std::vector<OpacityPoint>* gradientOpacity;  // empty: none
};

// A ray's shading terms (`light` and the direction to the eye, unit; G the gradient matrix).
RayShading MakeRayShading(const Vec3& light, const Vec3& toEye, const TransferFunction& tf,
                          const Mat3& G) {
  const Shading& sh = tf.shading;
  // The half-way vector serves the specular term alone (and costs a square root a ray).
  const Vec3 half = sh.specular > 0 ? ibr::Normalize(light + toEye) : Vec3{};
  auto f = [](double v) { return static_cast<float>(v); };
  return {f(light.x),         f(light.y),    f(light.z),    f(half.x),      f(half.y),
          f(half.z),          f(sh.ambient), f(sh.diffuse), f(sh.specular), f(sh.specularPower),
          f(G.m[0][0]),       f(G.m[0][1]),  f(G.m[0][2]),  f(G.m[1][0]),   f(G.m[1][1]),
          f(G.m[1][2]),       f(G.m[2][0]),  f(G.m[2][1]),  f(G.m[2][2]),   sh.enabled,
          &tf.gradientOpacity};
}

// The gradient's part of a sample: its opacity modulation and Phong shading of (cr, cg, cb).
// False when the sample becomes transparent.
template <typename T>
[[gnu::always_inline]] inline bool ShadeSample(const T* data, const Sampler& s, double px,
                                               double py, double pz, const RayShading& r,
                                               float* alpha, float* cr, float* cg, float* cb) {
  float grad[3];
  Gradient(data, s, px, py, pz, grad);
  const float gx = grad[0], gy = grad[1], gz = grad[2];
  float wx = r.G00 * gx + r.G01 * gy + r.G02 * gz;
  float wy = r.G10 * gx + r.G11 * gy + r.G12 * gz;
  float wz = r.G20 * gx + r.G21 * gy + r.G22 * gz;
  float gmag = std::sqrt(wx * wx + wy * wy + wz * wz);
  if (!r.gradientOpacity->empty()) {
    *alpha *= static_cast<float>(EvalOpacity(*r.gradientOpacity, gmag));
    if (!(*alpha > 0.0f)) return false;
  }
  if (!r.shade) return true;
  float intensity = r.ambient + r.diffuse;  // a flat region (no gradient) is lit fully
  float spec = 0.0f;
  if (gmag > 0.0f) {
    float inv = 1.0f / gmag;
    float nx = wx * inv, ny = wy * inv, nz = wz * inv;
    // Two-sided: the gradient's sign depends on which side is brighter, not on the view.
    float ndl = std::fabs(nx * r.L[0] + ny * r.L[1] + nz * r.L[2]);
    intensity = r.ambient + r.diffuse * ndl;
    if (r.specular > 0.0f)
      spec = r.specular * std::pow(std::fabs(nx * r.Hx + ny * r.Hy + nz * r.Hz), r.specularPower);
  }
  *cr = *cr * intensity + spec;
  *cg = *cg * intensity + spec;
  *cb = *cb * intensity + spec;
  return true;
}

// The transfer function at value v: opacity and colour interpolated between two lookup-table
// bins; false when the sample is transparent.
[[gnu::always_inline]] inline bool LookUp(const RayCaster::Lut& lut, float v, float* alpha,
                                          float* cr, float* cg, float* cb) {
  using Lut = RayCaster::Lut;
  const float f = std::clamp((v - lut.lo) * lut.scale, 0.0f, static_cast<float>(Lut::kSize - 1));
  const int bin = std::min(static_cast<int>(f), Lut::kSize - 2);
  const float fr = f - bin;
  const float* e = lut.rgba.data() + 4 * bin;
  *alpha = e[3] + fr * (e[7] - e[3]);
  if (!(*alpha > 0.0f)) return false;
  *cr = e[0] + fr * (e[4] - e[0]);
  *cg = e[1] + fr * (e[5] - e[1]);
  *cb = e[2] + fr * (e[6] - e[2]);
  return true;
}

// Lane `l` of a batch: the interior sample's voxels (the corners alone without
// a gradient), in SampleBatch's order.
template <typename T>
inline void LoadSample(const T* data, const Sampler& s, const Located& at, bool gradient, int l,
                       SampleBatch* b) {
  const ptrdiff_t sy = static_cast<ptrdiff_t>(s.sy), sz = static_cast<ptrdiff_t>(s.sz);
  const T* p = data + at.k * sz + at.j * sy + at.i;
  if constexpr (sizeof(T) <= 2) {  // as words (SampleBatch::packed)
    static_assert(std::endian::native == std::endian::little, "SampleBatch::packed's order");
    constexpr int n = sizeof(T);   // words an x line takes
    auto word = [&](ptrdiff_t at) {
      int32_t w;
      std::memcpy(&w, p + at, 4);
      return w;
    };
    const ptrdiff_t from = n == 1 ? -1 : 0;  // where the lines' ends' words start
    for (int w = 0; w < 4; ++w)
      for (int h = 0; h < n; ++h)
        b->packed[n * w + h][l] = word((w >> 1) * sz + (w & 1) * sy - 1 + 2 * h);
    if (!gradient) return;
    for (int u = 0; u < 2; ++u) {
      b->packed[4 * n + 2 * u][l] = word(u * sz - sy + from);
      b->packed[4 * n + 1 + 2 * u][l] = word(u * sz + 2 * sy + from);
      b->packed[4 * n + 4 + 2 * u][l] = word(u * sy - sz + from);
      b->packed[4 * n + 5 + 2 * u][l] = word(u * sy + 2 * sz + from);
    }
    return;
  }
  auto V = [&](int x, int y, int z) { return static_cast<float>(p[z * sz + y * sy + x]); };
  for (int c = 0; c < 8; ++c) b->voxel[c][l] = V(c & 1, (c >> 1) & 1, c >> 2);
  if (!gradient) return;
  for (int u = 0; u < 2; ++u)
    for (int w = 0; w < 2; ++w) {
      const int slot = 2 * (2 * u + w);
      b->voxel[8 + slot][l] = V(-1, w, u), b->voxel[9 + slot][l] = V(2, w, u);
      b->voxel[16 + slot][l] = V(w, -1, u), b->voxel[17 + slot][l] = V(w, 2, u);
      b->voxel[24 + slot][l] = V(w, u, -1), b->voxel[25 + slot][l] = V(w, u, 2);
    }
}

// Front-to-back compositing along one ray, and where it became visible and opaque.
struct RayComposite {
  float R = 0, G = 0, B = 0, A = 0;
  double depth = -1.0, firstDepth = -1.0;
  uint16_t object = 0, firstObject = 0;  // what the depth, and the first visible sample, lie on
  // One sample at camera depth t (dt after the previous lattice point; 0 for a surface) of
  // object `id`; true when opaque enough to stop.
  [[gnu::always_inline]] bool Add(double t, double dt, float alpha, float cr, float cg, float cb,
                                  float depthOpacity, float terminationOpacity, uint16_t id = 0) {
    const float w = (1.0f - A) * alpha;
    R += w * cr;
    G += w * cg;
    B += w * cb;
    A += w;
    if (firstDepth < 0) firstDepth = t, firstObject = id;
    if (depth < 0 && A >= depthOpacity) {
      object = id;
      // Linear in accumulated opacity between this sample and the previous lattice point.
      const float tau = depthOpacity;
      depth = t - dt * static_cast<double>((A - tau) / w);
    }
    return A >= terminationOpacity;
  }
  // Over the background; depth at the depth opacity, else where it first became visible.
  void Write(const Vec3& bg, Rgba8* color, float* outDepth, float* front,
             uint16_t* objectId) const {
    const float bgR = static_cast<float>(bg.x), bgG = static_cast<float>(bg.y),
                bgB = static_cast<float>(bg.z);
    const float rest = 1.0f - A;
    *color = {ToByte(R + rest * bgR), ToByte(G + rest * bgG), ToByte(B + rest * bgB), ToByte(A)};
    if (depth >= 0)
      *outDepth = static_cast<float>(depth);
    else if (firstDepth >= 0)
      *outDepth = static_cast<float>(firstDepth);  // faint pixel: where it first became visible
    else
      *outDepth = ibr::kBackgroundDepth;
    if (front) *front = firstDepth >= 0 ? static_cast<float>(firstDepth) : ibr::kBackgroundDepth;
    if (objectId) *objectId = depth >= 0 ? object : firstObject;
  }
};

// The lattice points of the ray o + t d (voxel space, point k at t = k dt) as batches locate them.
BatchRay BatchLattice(const Vec3& o, const Vec3& d, double dt, const Sampler& s,
                      const VoxelOccupancy& occupancy) {
  return {{o.x, o.y, o.z},
          {d.x, d.y, d.z},
          {s.n[0] - 1.0, s.n[1] - 1.0, s.n[2] - 1.0},
          dt,
          {s.n[0], s.n[1], s.n[2]},
          static_cast<int32_t>(occupancy.rowWords())};
}

// What a ray's batches share: its lattice, shading, the occupancy bits and opacity thresholds.
struct BatchedRay {
  BatchRay lattice;
  const BatchShading* shading;
  const float* light;  // the ray's light (RayShading::L)
  const VoxelOccupancy* occupancy;
  float depthOpacity, terminationOpacity;
};

// A ray's lattice points in SIMD batches: the points of non-empty macro cells, located
// a span (up to LatticeBatch::kSize points) at a time; the occupied interior ones gathered into a
// batch until it is full, across the spans of one march while fewer than half a batch are pending
// at a span's end (the points between them with a clear occupancy bit, and the empty cells, take no
// lane), interpolated and shaded in SIMD lanes; the other occupied ones taken by `sampleAt`; all
// composited in order and counted as they are composited (the same bits and counts as sampleAt
// alone, since nothing past the point where the ray became opaque is).
template <typename T, typename SampleFn>
class SampleGatherer {
 public:
  SampleGatherer(const T* data, const Sampler& s, const BatchedRay& r, SampleFn& sampleAt,
                 RayComposite* ray, uint64_t* samples, uint64_t* shaded)
      : data_(data),
        s_(s),
        r_(r),
        sampleAt_(sampleAt),
        ray_(ray),
        samples_(samples),
        shaded_(shaded) {}

  // Gathers the lattice points from..to; true when the ray became opaque.
  bool Add(int64_t from, int64_t to) {
    const uint64_t* words = r_.occupancy->words();
    const bool gradient = r_.shading->gradient;
    // The counts in registers across the loop, back in the members before each Flush().
    int pending = pending_, lanes = lanes_;
    for (int64_t base = from; base <= to; base += LatticeBatch::kSize) {
      const int n = static_cast<int>(std::min<int64_t>(LatticeBatch::kSize, to - base + 1));
      const uint32_t interior = LocateSampleBatch(r_.lattice, base, n, &located_);
      for (int l = 0; l < n; ++l) {
        if (!((words[located_.word[l]] >> located_.bit[l]) & 1)) continue;
        pendingK_[pending] = base + l;
        if (!((interior >> l) & 1)) {  // on the grid's outer layers: taken alone
          pendingLane_[pending++] = -1;
        } else {
          const Located at{located_.i[l],  located_.j[l],  located_.k[l],
                           located_.fx[l], located_.fy[l], located_.fz[l]};
          batch_.fx[lanes] = at.fx, batch_.fy[lanes] = at.fy, batch_.fz[lanes] = at.fz;
          LoadSample(data_, s_, at, gradient, lanes, &batch_);
          pendingLane_[pending++] = lanes++;
        }
        // A full batch is shaded at once, the rest of the located points gathered after it.
        if (lanes == SampleBatch::kSize || pending == kPending) {
          pending_ = pending, lanes_ = lanes;
          if (Flush()) return true;
          pending = lanes = 0;
        }
      }
    }
    pending_ = pending, lanes_ = lanes;
    // At a span's end, half a batch pending is composited: a ray that turns opaque there (a bone
    // surface) stops sooner; one that stays thin fills its batch across spans.
    return pending_ >= SampleBatch::kSize / 2 && Flush();
  }

  // Shades the gathered lanes and composites the pending points in order (what follows the point
  // where the ray became opaque is dropped); true when opaque.
  bool Flush() {
    if (lanes_) ShadeSampleBatch(*r_.shading, r_.light, lanes_, &batch_);
    const double dt = r_.lattice.dt;
    const bool gradient = r_.shading->gradient;
    const int pending = pending_;
    pending_ = lanes_ = 0;
    // The ray and the counts in registers, back in place around a point taken alone and at
    // the end.
    RayComposite ray = *ray_;
    uint64_t samples = 0, shaded = 0;
    auto store = [&] {
      *ray_ = ray, *samples_ += samples, *shaded_ += shaded;
      samples = shaded = 0;
    };
    for (int q = 0; q < pending; ++q) {
      const int64_t kk = pendingK_[q];
      const int l = pendingLane_[q];
      if (l < 0) {
        store();
        if (sampleAt_(kk)) return true;
        ray = *ray_;
        continue;
      }
      ++samples;
      if (!(batch_.alpha[l] > 0.0f)) continue;
      shaded += gradient;
      if (ray.Add(kk * dt, dt, batch_.alpha[l], batch_.r[l], batch_.g[l], batch_.b[l],
                  r_.depthOpacity, r_.terminationOpacity)) {
        store();
        return true;
      }
    }
    store();
    return false;
  }

 private:
  // Where the lattice points fall (up to LatticeBatch::kSize at a time), and the occupied interior
  // ones gathered in order into the shading batch: one batch per thread each, cleared once (a lane
  // without a sample of its own holds finite values).
  static thread_local LatticeBatch located_;
  static thread_local SampleBatch batch_;
  const T* data_;
  const Sampler& s_;
  const BatchedRay& r_;
  SampleFn& sampleAt_;
  RayComposite* ray_;
  uint64_t *samples_, *shaded_;
  // The occupied points pending in lattice order: a shading lane (>= 0) or -1 (taken alone).
  static constexpr int kPending = 2 * SampleBatch::kSize;
  int64_t pendingK_[kPending];
  int pendingLane_[kPending];
  int pending_ = 0, lanes_ = 0;
};

template <typename T, typename SampleFn>
thread_local LatticeBatch SampleGatherer<T, SampleFn>::located_{};
template <typename T, typename SampleFn>
thread_local SampleBatch SampleGatherer<T, SampleFn>::batch_{};

// A surface hit composited into the ray: shaded two-sided diffuse under the scene light with
// the transfer function's ambient and diffuse terms (no specular: view-independent, as DESIGN.md
// rule 6 asks; flat when the transfer function has shading off), at its opacity, depth exactly at
// the hit. True when the ray is then opaque enough to stop.
bool AddSurfaceHit(const SurfaceTracer& surfaces, const SurfaceHit& h, const Vec3& light,
                   const Shading& sh, float depthOpacity, float terminationOpacity,
                   RayComposite* ray) {
  const SurfaceMesh& m = surfaces.meshes()[h.surface];
  const float intensity =
      sh.enabled
          ? static_cast<float>(sh.ambient + sh.diffuse * std::fabs(ibr::Dot(h.normal, light)))
          : 1.0f;
  return ray->Add(h.t, 0.0, m.opacity, m.colour[0] * intensity, m.colour[1] * intensity,
                  m.colour[2] * intensity, depthOpacity, terminationOpacity,
                  static_cast<uint16_t>(h.surface + 1));
}

}  // namespace

namespace {

// The lattice points of non-empty cells not yet sampled, consecutive: sampled together (in
// order, so the same as cell by cell) when kSpan are pending, before a gap and at the end, so
// that a batch spans cells. Two batches' worth: the fastest on ch2, ch2better and the CT head
// (docs/benchmarks.md, "Longer spans").
template <typename SpanFn>
struct PendingSpan {
  static constexpr int kSpan = 2 * SampleBatch::kSize;
  SpanFn& sample;
  int64_t from, to;  // empty when to < from
  // Samples what is pending; true when the ray became opaque.
  bool Flush() {
    const bool opaque = to >= from && sample(from, to);
    from = to + 1;
    return opaque;
  }
  // Adds the points k..kLast; true when the ray became opaque.
  bool Add(int64_t k, int64_t kLast) {
    if (k != to + 1) {  // a gap: what is pending first
      if (Flush()) return true;
      from = k;
    }
    to = kLast;
    return to - from + 1 >= kSpan && Flush();
  }
};

}  // namespace

// Walk the macro cells the ray crosses (a 3D DDA); within a non-empty cell sample every lattice
// point before the exit, skip an empty cell's points. Cell boundaries are computed afresh for
// each cell (no accumulated error, MacroCellGrid::CellLo/CellHi). An empty cell whose neighbours
// are empty too (cellLeap_ = D > 1) is left in one jump to where the ray leaves the cube of cells
// within D - 1 of it, computed by the same face formula, and the walk restarts at the next lattice
// point as a hinted ray starts.
template <typename SpanFn>
inline void RayCaster::MarchMacroCells(const Vec3& o, const Vec3& d, double dt, int64_t k,
                                       int64_t kEnd, SpanFn& sampleSpan, uint64_t* skips) const {
  const auto& dims = volume_.dims();
  const std::array<int, 3>& cells = grid_.cells();
  constexpr int kS = MacroCellGrid::kSize;
  int c[3];
  double invD[3], tNext[3];
  int step[3];
  const double* exits[3];
  for (int a = 0; a < 3; ++a) {
    step[a] = d[a] > 0 ? 1 : (d[a] < 0 ? -1 : 0);
    invD[a] = d[a] != 0 ? 1.0 / d[a] : 0.0;
    exits[a] = grid_.ExitFaces(a, step[a]);
  }
  // The parameter where the ray leaves cell index ca along axis a.
  auto face = [&](int a, int ca) -> double {
    if (step[a] == 0) return 1e300;
    return (exits[a][ca] - o[a]) * invD[a];
  };
  // The cell of lattice point kk and its exits.
  auto enter = [&](int64_t kk) {
    const double t = kk * dt;
    for (int a = 0; a < 3; ++a) {
      double pa = o[a] + t * d[a];
      c[a] = std::clamp(static_cast<int>(std::max(pa, 0.0)), 0, dims[a] - 1) / kS;
      tNext[a] = face(a, c[a]);
    }
  };
  // The first lattice point at or after t.
  const double invDt = 1.0 / dt;
  auto latticeAfter = [&](double t) {
    const double q = t * invDt;
    int64_t kk = static_cast<int64_t>(q);
    return kk + (static_cast<double>(kk) < q);  // ceil without a libm call
  };
  PendingSpan<SpanFn> pending{sampleSpan, k, k - 1};
  enter(k);
  while (k <= kEnd) {
    const size_t cell = (static_cast<size_t>(c[2]) * cells[1] + c[1]) * cells[0] + c[0];
    const int leap = cellLeap_[cell];
    if (leap > 1) {
      double tCube = 1e300;
      for (int a = 0; a < 3; ++a)
        if (step[a] != 0)
          tCube =
              std::min(tCube, face(a, std::clamp(c[a] + step[a] * (leap - 1), 0, cells[a] - 1)));
      const int64_t kJump = latticeAfter(tCube);
      if (kJump > k) {  // else the cube ends before the next lattice point: step one cell
        ++*skips;
        k = kJump;
        if (k > kEnd) break;
        enter(k);
        continue;
      }
    }
    const int a =
        tNext[0] < tNext[1] ? (tNext[0] < tNext[2] ? 0 : 2) : (tNext[1] < tNext[2] ? 1 : 2);
    // Lattice points strictly before the exit belong to this cell.
    const int64_t kLast = std::min(latticeAfter(tNext[a]) - 1, kEnd);
    if (leap > 0) {
      if (kLast >= k) {
        ++*skips;
        k = kLast + 1;
      }
    } else if (kLast >= k) {
      if (pending.Add(k, kLast)) return;
      k = kLast + 1;
    }
    c[a] += step[a];
    if (c[a] < 0 || c[a] >= cells[a]) break;
    tNext[a] = face(a, c[a]);
  }
  pending.Flush();
}

// The surfaces along one ray, nearest first, with the volume's samples between them: the
// lattice points in front of a surface, the surface, then on behind it, until the ray is opaque.
template <typename MarchFn, typename SurfaceFn>
void RayCaster::MarchWithSurfaces(const Vec3& eye, const Vec3& dirWorld, double dt,
                                  double startDepth, int64_t k, int64_t kEnd, MarchFn& march,
                                  SurfaceFn& addSurface) const {
  double from = std::max(startDepth, 0.0);
  SurfaceHit hit;
  while (true) {
    const bool found = surfaces_->Intersect(eye, dirWorld, from, 1e300, &hit);
    // Lattice points strictly in front of the hit come before it.
    const int64_t kBefore = found ? static_cast<int64_t>(std::ceil(hit.t / dt)) - 1 : kEnd;
    if (march(k, std::min(kEnd, kBefore)) || !found || addSurface(hit)) return;
    k = std::max(k, kBefore + 1);
    from = hit.t;  // the next query starts strictly behind this hit
  }
}

template <typename T>
void RayCaster::CastRay(const T* data, const ibr::Camera& camera, const Vec3& dirWorld,
                        float startDepth, Rgba8* outColor, float* outDepth, float* outFront,
                        uint16_t* outObject, uint64_t counters[3]) const {
  const auto& dims = volume_.dims();
  const Sampler s{{dims[0], dims[1], dims[2]},
                  static_cast<size_t>(dims[0]),
                  static_cast<size_t>(dims[0]) * dims[1]};
  const Vec3 o = voxelFromWorld_(camera.eye());
  const Vec3 d = voxelFromWorld_.ApplyToVector(dirWorld);
  double t0, t1;
  const bool inGrid = ClipToGrid(o, d, dims, &t0, &t1);
  RayComposite ray;
  if (!inGrid && !surfaces_) {
    ray.Write(settings_.background, outColor, outDepth, outFront, outObject);
    return;
  }
  const double dirLength = ibr::Length(dirWorld);
  const double dt = sampleDistance_ / dirLength;  // camera-depth step for sampleDistance mm
  // Samples sit on a lattice anchored at the eye, so skipping and hints never shift them.
  const int64_t k =
      inGrid ? static_cast<int64_t>(std::ceil(std::max(t0, static_cast<double>(startDepth)) / dt))
             : 1;
  const int64_t kEnd = inGrid ? static_cast<int64_t>(std::floor(t1 / dt)) : 0;
  // The direction to the eye serves a camera light and the specular term alone.
  const bool towardsEye = settings_.light != LightMode::kScene || tf_.shading.specular > 0;
  const Vec3 toEye = towardsEye ? (-1.0 / dirLength) * dirWorld : Vec3{};
  const Vec3 light = settings_.light == LightMode::kScene ? settings_.sceneLight : toEye;
  const bool needGradient = tf_.shading.enabled || !tf_.gradientOpacity.empty();
  const RayShading shading = MakeRayShading(light, toEye, tf_, worldGradientFromVoxelGradient_);
  uint64_t samples = 0, shaded = 0, skipped = 0;
  const float depthOpacity = static_cast<float>(settings_.depthOpacity);
  const float terminationOpacity = static_cast<float>(settings_.terminationOpacity);
  const bool skipping = settings_.emptySpaceSkipping;
  // One lattice sample; returns true when the ray is opaque enough to stop.
  auto sampleAt = [&](int64_t kk) -> bool {
    const double t = kk * dt;
    const double px = o.x + t * d.x, py = o.y + t * d.y, pz = o.z + t * d.z;
    const Located at = Locate(s, px, py, pz);
    if (skipping && !occupancy_.Test(at.i, at.j, at.k)) return false;
    ++samples;
    float alpha, cr, cg, cb;
    if (!LookUp(lut_, Trilinear(data, s, at), &alpha, &cr, &cg, &cb)) return false;
    if (needGradient) {
      ++shaded;
      if (!ShadeSample(data, s, px, py, pz, shading, &alpha, &cr, &cg, &cb)) return false;
    }
    return ray.Add(t, dt, alpha, cr, cg, cb, depthOpacity, terminationOpacity);
  };
  // The lattice points from..to (of a non-empty macro cell when skipping), in SIMD batches when
  // batched_; true when the ray became opaque.
  const BatchRay lattice = BatchLattice(o, d, dt, s, occupancy_);
  const BatchedRay batched{lattice,     &batchShading_, shading.L,
                           &occupancy_, depthOpacity,   terminationOpacity};
  SampleGatherer<T, decltype(sampleAt)> gatherer(data, s, batched, sampleAt, &ray, &samples,
                                                 &shaded);
  auto sampleSpan = [&](int64_t from, int64_t to) -> bool {
    if (batched_) return gatherer.Add(from, to);
    for (int64_t kk = from; kk <= to; ++kk)
      if (sampleAt(kk)) return true;
    return false;
  };
  // The samples from..to, all composited before it returns; true when the ray became opaque.
  auto march = [&](int64_t from, int64_t to) -> bool {
    if (skipping)
      MarchMacroCells(o, d, dt, from, to, sampleSpan, &skipped);
    else
      sampleSpan(from, to);
    gatherer.Flush();  // nothing pending once opaque, nor without batches
    return ray.A >= terminationOpacity;
  };
  auto addSurface = [&](const SurfaceHit& h) {
    return AddSurfaceHit(*surfaces_, h, light, tf_.shading, depthOpacity, terminationOpacity, &ray);
  };
  if (surfaces_)
    MarchWithSurfaces(camera.eye(), dirWorld, dt, startDepth, k, kEnd, march, addSurface);
  else
    march(k, kEnd);
  counters[0] += samples, counters[1] += shaded, counters[2] += skipped;
  ray.Write(settings_.background, outColor, outDepth, outFront, outObject);
}

template <typename T>
void RayCaster::RenderTile(const T* data, int x0, int x1, int y0, int y1, const float* entry,
                           Frame* frame) const {
  uint64_t counters[3] = {0, 0, 0}, emptyRays = 0;
  const int w = frame->width();
  const ibr::Camera& camera = frame->camera;
  // Camera::RayDirection, forward() + RayOffsetX + RayOffsetY in that order, from its sums per
  // column and terms per row.
  std::vector<Vec3> column(static_cast<size_t>(x1 - x0));
  for (int x = x0; x < x1; ++x) column[x - x0] = camera.forward() + camera.RayOffsetX(x + 0.5);
  for (int y = y0; y < y1; ++y) {
    const Vec3 row = camera.RayOffsetY(y + 0.5);
    for (int x = x0; x < x1; ++x) {
      size_t i = static_cast<size_t>(y) * w + x;
      float* front = frame->front.empty() ? nullptr : &frame->front[i];
      uint16_t* object = frame->objectId.empty() ? nullptr : &frame->objectId[i];
      if (entry && !(entry[i] < std::numeric_limits<float>::infinity())) {
        // No non-empty cell on the ray: what a ray that adds no sample writes.
        RayComposite().Write(settings_.background, &frame->color[i], &frame->depth[i], front,
                             object);
        ++emptyRays;
        continue;
      }
      CastRay(data, camera, column[x - x0] + row, entry ? entry[i] : 0.0f, &frame->color[i],
              &frame->depth[i], front, object, counters);
    }
  }
  stats_.rays += static_cast<uint64_t>(y1 - y0) * (x1 - x0);
  stats_.samples += counters[0];
  stats_.shadedSamples += counters[1];
  stats_.emptySkips += counters[2];
  stats_.emptyRays += emptyRays;
}

void RayCaster::RenderFrame(Frame* frame) const {
  if (surfaces_) frame->objectId.assign(frame->PixelCount(), 0);
  std::vector<float> entryDepths;
  const bool entries =
      entryDepths_ && !surfaces_ && entryDepths_->Raster(frame->camera, &entryDepths);
  const float* entry = entries ? entryDepths.data() : nullptr;
  DispatchScalar(volume_.type(), const_cast<void*>(volume_.raw()), [&](const auto* data) {
    // Square tiles: neighbouring rays share cache lines of the volume.
    tbb::parallel_for(tbb::blocked_range2d<int>(0, frame->height(), 16, 0, frame->width(), 16),
                      [&](const tbb::blocked_range2d<int>& r) {
                        RenderTile(data, r.cols().begin(), r.cols().end(), r.rows().begin(),
                                   r.rows().end(), entry, frame);
                      });
  });
}

void RayCaster::RenderPixels(std::span<const ibr::PixelRequest> pixels, Frame* frame) const {
  const int w = frame->width();
  const size_t count = frame->PixelCount();
  // The object ids of the listed pixels, when the frame holds an id plane.
  const bool objects = surfaces_ && frame->objectId.size() == count;
  DispatchScalar(volume_.type(), const_cast<void*>(volume_.raw()), [&](const auto* data) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, pixels.size(), 256),
                      [&](const tbb::blocked_range<size_t>& r) {
                        uint64_t counters[3] = {0, 0, 0};
                        for (size_t n = r.begin(); n != r.end(); ++n) {
                          const ibr::PixelRequest& p = pixels[n];
                          if (p.index >= count) continue;  // out of frame: ignored
                          const double px = static_cast<double>(p.index % w) + 0.5;
                          const double py = static_cast<double>(p.index / w) + 0.5;
                          CastRay(data, frame->camera, frame->camera.RayDirection(px, py),
                                  p.depthHint, &frame->color[p.index], &frame->depth[p.index],
                                  nullptr, objects ? &frame->objectId[p.index] : nullptr, counters);
                        }
                        stats_.rays += r.size();
                        stats_.samples += counters[0];
                        stats_.shadedSamples += counters[1];
                        stats_.emptySkips += counters[2];
                      });
  });
}

}  // namespace vol
