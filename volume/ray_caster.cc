#include "volume/ray_caster.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace vol {

using ibr::Frame;
using ibr::Rgba8;
using ibr::Status;
using ibr::StatusCode;

ibr::StatusOr<std::unique_ptr<RayCaster>> RayCaster::Create(const Volume& volume,
                                                            const TransferFunction& tf,
                                                            const RenderSettings& s) {
  IBR_RETURN_IF_ERROR(ValidateTransferFunction(tf));
  if (!(s.sampleDistance >= 0) || !std::isfinite(s.sampleDistance))
    return Status(StatusCode::kInvalidArgument, "sample distance must be >= 0");
  if (!(s.depthOpacity > 0 && s.depthOpacity <= 1) ||
      !(s.terminationOpacity > 0 && s.terminationOpacity <= 1))
    return Status(StatusCode::kInvalidArgument, "opacity thresholds must be in (0, 1]");
  if (!(Length(s.sceneLight) > 0) || !std::isfinite(Length(s.sceneLight)))
    return Status(StatusCode::kInvalidArgument, "scene light direction must be non-zero");
  return std::unique_ptr<RayCaster>(new RayCaster(volume, tf, s));
}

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
  // d value / d world = direction * diag(1 / spacing) * (d value / d voxel).
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      worldGradientFromVoxelGradient_.m[r][c] = g.direction.m[r][c] / g.spacing[c];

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
  // skipping it changes no result bit.
  emptyCell_.assign(grid_.CellCount(), 0);
  if (s.emptySpaceSkipping) {
    for (size_t c = 0; c < grid_.CellCount(); ++c) {
      float f0 = (grid_.Min(c) - lut_.lo) * lut_.scale;
      float f1 = (grid_.Max(c) - lut_.lo) * lut_.scale;
      int b0 = std::clamp(static_cast<int>(std::floor(f0)), 0, Lut::kSize - 1);
      int b1 = std::clamp(static_cast<int>(std::floor(f1)) + 1, 0, Lut::kSize - 1);
      bool empty = true;
      for (int b = b0; b <= b1 && empty; ++b) empty = lut_.rgba[4 * b + 3] == 0.0f;
      emptyCell_[c] = empty;
    }
  }
}

size_t RayCaster::AccelerationBytes() const {
  return grid_.ByteSize() + emptyCell_.size() + lut_.rgba.size() * sizeof(float);
}

namespace {

struct Sampler {
  int n[3];
  size_t sy, sz;
};

template <typename T>
inline float Trilinear(const T* data, const Sampler& s, double px, double py, double pz) {
  float x = static_cast<float>(std::clamp(px, 0.0, static_cast<double>(s.n[0] - 1)));
  float y = static_cast<float>(std::clamp(py, 0.0, static_cast<double>(s.n[1] - 1)));
  float z = static_cast<float>(std::clamp(pz, 0.0, static_cast<double>(s.n[2] - 1)));
  int i = static_cast<int>(x), j = static_cast<int>(y), k = static_cast<int>(z);
  float fx = x - i, fy = y - j, fz = z - k;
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

inline uint8_t ToByte(float v) {
  float s = v * 255.0f + 0.5f;
  if (!(s > 0.0f)) return 0;
  if (s >= 255.0f) return 255;
  return static_cast<uint8_t>(s);
}

}  // namespace

template <typename T>
void RayCaster::CastRay(const T* data, const ibr::Camera& camera, int x, int y, float startDepth,
                        Rgba8* outColor, float* outDepth, uint64_t counters[3]) const {
  const auto& dims = volume_.dims();
  const Sampler s{{dims[0], dims[1], dims[2]},
                  static_cast<size_t>(dims[0]),
                  static_cast<size_t>(dims[0]) * dims[1]};
  const Vec3 dirWorld = camera.RayDirection(x + 0.5, y + 0.5);
  const Vec3 o = voxelFromWorld_(camera.eye());
  const Vec3 d = voxelFromWorld_.ApplyToVector(dirWorld);
  const Vec3& bg = settings_.background;

  // Clip to the grid's box [-0.5, n - 0.5] and to the front of the camera (t is camera depth).
  double t0 = 0.0, t1 = 1e300;
  for (int a = 0; a < 3; ++a) {
    double lo = -0.5, hi = dims[a] - 0.5;
    if (d[a] == 0.0) {
      if (o[a] < lo || o[a] > hi) t1 = -1;
      continue;
    }
    double ta = (lo - o[a]) / d[a], tb = (hi - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  const float bgR = static_cast<float>(bg.x), bgG = static_cast<float>(bg.y),
              bgB = static_cast<float>(bg.z);
  auto background = [&] {
    *outColor = {ToByte(bgR), ToByte(bgG), ToByte(bgB), 0};
    *outDepth = ibr::kBackgroundDepth;
  };
  if (!(t0 < t1)) return background();

  const double dirLength = ibr::Length(dirWorld);
  const double dt = sampleDistance_ / dirLength;  // camera-depth step for sampleDistance mm
  // Samples sit on a lattice anchored at the eye, so skipping and hints never shift them.
  int64_t k = static_cast<int64_t>(std::ceil(std::max(t0, static_cast<double>(startDepth)) / dt));
  const int64_t kEnd = static_cast<int64_t>(std::floor(t1 / dt));

  const Vec3 toEye = (-1.0 / dirLength) * dirWorld;
  const Vec3 light = settings_.light == LightMode::kScene ? settings_.sceneLight : toEye;
  const float Lx = light.x, Ly = light.y, Lz = light.z;
  const Shading& sh = tf_.shading;
  const bool needGradient = sh.enabled || !tf_.gradientOpacity.empty();
  Vec3 half = ibr::Normalize(light + toEye);
  const float Hx = half.x, Hy = half.y, Hz = half.z;
  const float ambient = sh.ambient, diffuse = sh.diffuse, specular = sh.specular;
  const Mat3& G = worldGradientFromVoxelGradient_;
  const std::array<int, 3>& cells = grid_.cells();
  const float* lut = lut_.rgba.data();

  float R = 0, Gc = 0, B = 0, A = 0;
  double depth = -1.0, firstDepth = -1.0;
  uint64_t samples = 0, shaded = 0, skipped = 0;
  for (; k <= kEnd; ++k) {
    const double t = k * dt;
    const double px = o.x + t * d.x, py = o.y + t * d.y, pz = o.z + t * d.z;
    if (settings_.emptySpaceSkipping) {
      int ix = std::clamp(static_cast<int>(std::max(px, 0.0)), 0, dims[0] - 1) / MacroCellGrid::kSize;
      int iy = std::clamp(static_cast<int>(std::max(py, 0.0)), 0, dims[1] - 1) / MacroCellGrid::kSize;
      int iz = std::clamp(static_cast<int>(std::max(pz, 0.0)), 0, dims[2] - 1) / MacroCellGrid::kSize;
      size_t cell = (static_cast<size_t>(iz) * cells[1] + iy) * cells[0] + ix;
      if (emptyCell_[cell]) {
        // Leave the cell: the exit parameter over the three slabs of its (clamped) extent.
        const int c[3] = {ix, iy, iz};
        double tExit = 1e300;
        for (int a = 0; a < 3; ++a) {
          if (d[a] > 0) {
            double hi = c[a] == cells[a] - 1 ? dims[a] - 0.5 : (c[a] + 1) * MacroCellGrid::kSize;
            tExit = std::min(tExit, (hi - o[a]) / d[a]);
          } else if (d[a] < 0) {
            double lo = c[a] == 0 ? -0.5 : c[a] * MacroCellGrid::kSize;
            tExit = std::min(tExit, (lo - o[a]) / d[a]);
          }
        }
        ++skipped;
        int64_t next = static_cast<int64_t>(std::ceil(tExit / dt));
        k = std::max(k, next - 1);  // the loop's ++k makes it at least k + 1
        continue;
      }
    }
    ++samples;
    float v = Trilinear(data, s, px, py, pz);
    float f = std::clamp((v - lut_.lo) * lut_.scale, 0.0f, static_cast<float>(Lut::kSize - 1));
    int bin = std::min(static_cast<int>(f), Lut::kSize - 2);
    float fr = f - bin;
    const float* e = lut + 4 * bin;
    float alpha = e[3] + fr * (e[7] - e[3]);
    if (!(alpha > 0.0f)) continue;
    float cr = e[0] + fr * (e[4] - e[0]);
    float cg = e[1] + fr * (e[5] - e[1]);
    float cb = e[2] + fr * (e[6] - e[2]);
    if (needGradient) {
      ++shaded;
      float gx = 0.5f * (Trilinear(data, s, px + 1, py, pz) - Trilinear(data, s, px - 1, py, pz));
      float gy = 0.5f * (Trilinear(data, s, px, py + 1, pz) - Trilinear(data, s, px, py - 1, pz));
      float gz = 0.5f * (Trilinear(data, s, px, py, pz + 1) - Trilinear(data, s, px, py, pz - 1));
      float wx = static_cast<float>(G.m[0][0]) * gx + static_cast<float>(G.m[0][1]) * gy +
                 static_cast<float>(G.m[0][2]) * gz;
      float wy = static_cast<float>(G.m[1][0]) * gx + static_cast<float>(G.m[1][1]) * gy +
                 static_cast<float>(G.m[1][2]) * gz;
      float wz = static_cast<float>(G.m[2][0]) * gx + static_cast<float>(G.m[2][1]) * gy +
                 static_cast<float>(G.m[2][2]) * gz;
      float gmag = std::sqrt(wx * wx + wy * wy + wz * wz);
      if (!tf_.gradientOpacity.empty()) {
        alpha *= static_cast<float>(EvalOpacity(tf_.gradientOpacity, gmag));
        if (!(alpha > 0.0f)) continue;
      }
      if (sh.enabled) {
        float intensity = ambient + diffuse;  // a flat region (no gradient) is lit fully
        float spec = 0.0f;
        if (gmag > 0.0f) {
          float inv = 1.0f / gmag;
          float nx = wx * inv, ny = wy * inv, nz = wz * inv;
          // Two-sided: the gradient's sign depends on which side is brighter, not on the view.
          float ndl = std::fabs(nx * Lx + ny * Ly + nz * Lz);
          intensity = ambient + diffuse * ndl;
          if (specular > 0.0f)
            spec = specular * std::pow(std::fabs(nx * Hx + ny * Hy + nz * Hz),
                                       static_cast<float>(sh.specularPower));
        }
        cr = cr * intensity + spec;
        cg = cg * intensity + spec;
        cb = cb * intensity + spec;
      }
    }
    const float w = (1.0f - A) * alpha;
    R += w * cr;
    Gc += w * cg;
    B += w * cb;
    A += w;
    if (firstDepth < 0) firstDepth = t;
    if (depth < 0 && A >= settings_.depthOpacity) {
      // Linear in accumulated opacity between this sample and the previous lattice point.
      const float tau = static_cast<float>(settings_.depthOpacity);
      depth = t - dt * static_cast<double>((A - tau) / w);
    }
    if (A >= settings_.terminationOpacity) break;
  }
  counters[0] += samples;
  counters[1] += shaded;
  counters[2] += skipped;
  const float rest = 1.0f - A;
  *outColor = {ToByte(R + rest * bgR), ToByte(Gc + rest * bgG), ToByte(B + rest * bgB), ToByte(A)};
  if (depth >= 0)
    *outDepth = static_cast<float>(depth);
  else if (firstDepth >= 0)
    *outDepth = static_cast<float>(firstDepth);  // faint pixel: where it first became visible
  else
    *outDepth = ibr::kBackgroundDepth;
}

template <typename T>
void RayCaster::RenderRows(const T* data, int y0, int y1, Frame* frame) const {
  uint64_t counters[3] = {0, 0, 0};
  const int w = frame->width();
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < w; ++x) {
      size_t i = static_cast<size_t>(y) * w + x;
      CastRay(data, frame->camera, x, y, 0.0f, &frame->color[i], &frame->depth[i], counters);
    }
  stats_.rays += static_cast<uint64_t>(y1 - y0) * w;
  stats_.samples += counters[0];
  stats_.shadedSamples += counters[1];
  stats_.skippedCells += counters[2];
}

void RayCaster::RenderFrame(Frame* frame) const {
  DispatchScalar(volume_.type(), const_cast<void*>(volume_.raw()), [&](const auto* data) {
    tbb::parallel_for(tbb::blocked_range<int>(0, frame->height(), 2),
                      [&](const tbb::blocked_range<int>& r) {
                        RenderRows(data, r.begin(), r.end(), frame);
                      });
  });
}

void RayCaster::RenderPixels(std::span<const ibr::PixelRequest> pixels, Frame* frame) const {
  const int w = frame->width();
  const size_t count = frame->PixelCount();
  DispatchScalar(volume_.type(), const_cast<void*>(volume_.raw()), [&](const auto* data) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, pixels.size(), 256),
                      [&](const tbb::blocked_range<size_t>& r) {
                        uint64_t counters[3] = {0, 0, 0};
                        for (size_t n = r.begin(); n != r.end(); ++n) {
                          const ibr::PixelRequest& p = pixels[n];
                          if (p.index >= count) continue;  // out of frame: ignored
                          CastRay(data, frame->camera, static_cast<int>(p.index % w),
                                  static_cast<int>(p.index / w), p.depthHint,
                                  &frame->color[p.index], &frame->depth[p.index], counters);
                        }
                        stats_.rays += r.size();
                        stats_.samples += counters[0];
                        stats_.shadedSamples += counters[1];
                        stats_.skippedCells += counters[2];
                      });
  });
}

}  // namespace vol
