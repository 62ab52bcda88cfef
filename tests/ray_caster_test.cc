#include "volume/ray_caster.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <hwy/targets.h>
#include <tbb/global_control.h>

#include "test_util.h"
#include "volume/macro_cell_grid.h"
#include "volume/phantom.h"

namespace vol {
namespace {

using ibr::Camera;
using ibr::CameraPose;
using ibr::Frame;


TransferFunction Opaque(double threshold, bool shade) {
  TransferFunction tf;
  tf.opacity = {{threshold - 0.5, 0.0}, {threshold + 0.5, 1.0}};
  tf.color = {{0, 1, 1, 1}};
  tf.shading.enabled = shade;
  return tf;
}

Frame Render(const Volume& v, const TransferFunction& tf, const Camera& cam,
             RenderSettings s = {}) {
  auto caster = RayCaster::Create(v, tf, s).value();
  Frame f(cam);
  caster->RenderFrame(&f);
  return f;
}

bool SameFrame(const Frame& a, const Frame& b) {
  return a.color == b.color &&
         std::memcmp(a.depth.data(), b.depth.data(), a.depth.size() * sizeof(float)) == 0;
}

Volume Head(int n = 48) {
  PhantomSpec spec;
  spec.kind = PhantomKind::kHead;
  spec.dims = {n, n, n};
  spec.spacing = {220.0 / n, 220.0 / n, 220.0 / n};
  return MakePhantom(spec).value();
}

TEST(RayCaster, EmptyVolumeGivesBackground) {
  VolumeGeometry g;
  g.dims = {16, 16, 16};
  Volume v = Volume::Allocate(g, ScalarType::kUInt8).value();
  v.UpdateRange();
  RenderSettings s;
  s.background = {0.2, 0.4, 0.6};
  Frame f = Render(v, Opaque(100, true), LookAt({8, -60, 8}, {8, 8, 8}, 32, 24), s);
  for (size_t i = 0; i < f.PixelCount(); ++i) {
    ASSERT_EQ(f.color[i], (ibr::Rgba8{51, 102, 153, 0}));
    ASSERT_EQ(f.depth[i], ibr::kBackgroundDepth);
  }
}

TEST(RayCaster, ConstantSlabHasItsKnownOpacity) {
  VolumeGeometry g;
  g.dims = {8, 8, 20};
  g.spacing = {1, 1, 1.5};
  Volume v = Volume::Allocate(g, ScalarType::kUInt8).value();
  std::memset(v.raw(), 100, v.ByteSize());
  v.UpdateRange();
  TransferFunction tf;
  const double a = 0.02;  // opacity per mm
  tf.opacity = {{0, a}, {255, a}};
  tf.color = {{0, 1, 0.5, 0.25}};
  tf.shading.enabled = false;
  RenderSettings s;
  s.terminationOpacity = 1.0;
  s.sampleDistance = 0.25;
  auto caster = RayCaster::Create(v, tf, s).value();
  // Look straight down +z through the slab's centre: the centre pixel's ray is the axis.
  Vec3 c = g.WorldFromVoxel()(Vec3(3.5, 3.5, 9.5));
  Camera cam = LookAt(c - Vec3(0, 0, 100), c, 5, 5, 10, {0, 1, 0});
  Frame f(cam);
  caster->RenderFrame(&f);
  // Slab from z = -0.75 to 29.25 mm; the eye is at z = c.z - 100.
  double t0 = 100 - 15.0, t1 = 100 + 15.0;
  double dt = s.sampleDistance;
  int64_t n =
      static_cast<int64_t>(std::floor(t1 / dt)) - static_cast<int64_t>(std::ceil(t0 / dt)) + 1;
  double perSample = 1 - std::pow(1 - a, dt);
  double expected = 1 - std::pow(1 - perSample, static_cast<double>(n));
  const ibr::Rgba8 px = f.color[2 * 5 + 2];
  EXPECT_NEAR(px.a, expected * 255, 1.0);
  // The continuous answer for 30 mm: 1 - (1 - a)^30, within one sample's opacity.
  EXPECT_NEAR(px.a / 255.0, 1 - std::pow(1 - a, 30.0), perSample + 1.0 / 255);
  EXPECT_NEAR(px.r, expected * 255, 1.0);
  EXPECT_NEAR(px.g, expected * 0.5 * 255, 1.0);
  // Depth: where opacity reaches 0.5 is never (it stays below): the faint-pixel rule gives the
  // first visible sample, the slab's front face.
  ASSERT_LT(expected, 0.5);
  EXPECT_NEAR(f.depth[2 * 5 + 2], t0, dt);
}

// Camera depth of the first intersection of the ray (eye + t dir) with a sphere, or -1.
double SphereHit(Vec3 eye, Vec3 dir, Vec3 center, double r, double* margin) {
  Vec3 oc = eye - center;
  double a = Dot(dir, dir), b = 2 * Dot(oc, dir), c = Dot(oc, oc) - r * r;
  double disc = b * b - 4 * a * c;
  // How far the ray passes from the centre, relative to r.
  double closest = ibr::Length(oc - (Dot(oc, dir) / a) * dir);
  *margin = closest / r;
  if (disc < 0) return -1;
  return (-b - std::sqrt(disc)) / (2 * a);
}

void CheckSphereDepth(const PhantomSpec& spec, double tolerance) {
  Volume v = MakePhantom(spec).value();
  Vec3 center;
  double r;
  SpherePhantomGeometry(spec, &center, &r);
  RenderSettings s;
  auto caster = RayCaster::Create(v, Opaque(127.5, true), s).value();
  Camera cam = LookAt(center + Vec3(20, -3.2 * r, 15), center, 64, 64, 55);
  Frame f(cam);
  caster->RenderFrame(&f);
  int hits = 0, misses = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      Vec3 dir = cam.RayDirection(x + 0.5, y + 0.5);
      double margin;
      double t = SphereHit(cam.eye(), dir, center, r, &margin);
      float depth = f.depth[y * 64 + x];
      if (margin < 0.8) {
        ++hits;
        ASSERT_NEAR(depth, t, tolerance) << x << "," << y;
      } else if (margin > 1.15) {
        ++misses;
        ASSERT_EQ(depth, ibr::kBackgroundDepth) << x << "," << y;
      }
    }
  EXPECT_GT(hits, 300);
  EXPECT_GT(misses, 300);
}

TEST(RayCaster, SphereDepthMatchesTheAnalyticDistance) {
  PhantomSpec spec;
  spec.dims = {64, 64, 64};
  RenderSettings s;
  // Half a step for the sample lattice, a tenth of a voxel for trilinear reconstruction.
  CheckSphereDepth(spec, 0.5 * 0.5 + 0.1);
}

TEST(RayCaster, SphereDepthHoldsOnAnObliqueAnisotropicGrid) {
  PhantomSpec spec;
  spec.dims = {60, 50, 80};
  spec.spacing = {1.0, 1.2, 0.75};
  spec.direction = ObliqueDirection();
  // The grid moves and stretches; the sphere stays where it is in world space.
  CheckSphereDepth(spec, 0.5 * 0.375 + 0.5 * 1.2);
}

// A gantry-tilted DICOM series is a sheared grid: the third axis leans 20 degrees off the
// slice normal (volume/dicom_slices.h).
ibr::Mat3 ShearedDirection() {
  const double t = 20 * 3.14159265358979323846 / 180;
  ibr::Mat3 d;
  d.m[1][2] = std::sin(t);
  d.m[2][2] = std::cos(t);
  return d;
}

TEST(RayCaster, SphereDepthHoldsOnAShearedGrid) {
  PhantomSpec spec;
  spec.dims = {64, 64, 70};
  spec.direction = ShearedDirection();
  CheckSphereDepth(spec, 0.5 * 0.5 + 0.5);
}

// RMS colour difference over the pixels both frames hit.
double ShadedRms(const Frame& a, const Frame& b) {
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < a.depth.size(); ++i) {
    if (a.depth[i] == ibr::kBackgroundDepth || b.depth[i] == ibr::kBackgroundDepth) continue;
    const ibr::Rgba8 p = a.color[i], q = b.color[i];
    for (double d : {p.r - q.r, p.g - q.g, p.b - q.b}) sum += d * d;
    n += 3;
  }
  EXPECT_GT(n, 900);
  return std::sqrt(sum / std::max(n, 1));
}

// Shading takes the gradient in world space: on a sheared grid it needs the inverse transpose of
// the grid's matrix, not direction / spacing. The same sphere on a sheared grid differs from the
// plain grid's picture no more than on an oblique orthonormal grid, where only the resampling
// differs (measured: oblique 11.8, sheared 8.9; with direction / spacing 21.9).
TEST(RayCaster, ShadingOnAShearedGridMatchesAPlainGrid) {
  PhantomSpec plain;
  plain.dims = {64, 64, 64};
  PhantomSpec oblique = plain;
  oblique.direction = ObliqueDirection();
  PhantomSpec sheared = plain;
  sheared.dims = {64, 64, 70};
  sheared.direction = ShearedDirection();
  Vec3 center;
  double r;
  SpherePhantomGeometry(plain, &center, &r);
  Camera cam = LookAt(center + Vec3(20, -3.2 * r, 15), center, 64, 64, 55);
  auto render = [&](const PhantomSpec& spec) {
    return Render(MakePhantom(spec).value(), Opaque(127.5, true), cam);
  };
  const Frame reference = render(plain);
  const double floor = ShadedRms(reference, render(oblique));
  EXPECT_LT(ShadedRms(reference, render(sheared)), 1.25 * floor);
}

TEST(RayCaster, PixelListMatchesWholeFrameBitForBit) {
  Volume v = Head();
  TransferFunction tf = PresetTransferFunction("ct-skin").value();
  auto caster = RayCaster::Create(v, tf, {}).value();
  Camera cam = LookAt({40, -400, 60}, {0, 0, 0}, 96, 80);
  Frame whole(cam);
  caster->RenderFrame(&whole);
  std::vector<ibr::PixelRequest> list;
  for (uint32_t i = 3; i < whole.PixelCount(); i += 7) list.push_back({i, 0.0f});
  Frame partial(cam);
  caster->RenderPixels(list, &partial);
  int visible = 0;
  for (const auto& p : list) {
    ASSERT_EQ(partial.color[p.index], whole.color[p.index]) << p.index;
    ASSERT_EQ(std::memcmp(&partial.depth[p.index], &whole.depth[p.index], 4), 0) << p.index;
    visible += whole.depth[p.index] != ibr::kBackgroundDepth;
  }
  EXPECT_GT(visible, 100);
}

TEST(RayCaster, SameFrameAtOneTwoAndEightThreads) {
  Volume v = Head();
  TransferFunction tf = PresetTransferFunction("ct-bone").value();
  Camera cam = LookAt({300, -300, 100}, {0, 0, 0}, 80, 64);
  std::vector<Frame> frames;
  for (int threads : {1, 2, 8}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    frames.push_back(Render(v, tf, cam));
  }
  EXPECT_TRUE(SameFrame(frames[0], frames[1]));
  EXPECT_TRUE(SameFrame(frames[0], frames[2]));
}

TEST(RayCaster, EmptySpaceSkippingChangesNoBitAndSavesSamples) {
  Volume v = Head(64);
  TransferFunction tf = PresetTransferFunction("ct-bone").value();
  Camera cam = LookAt({0, -450, 80}, {0, 0, 0}, 64, 64);
  RenderSettings on, off;
  off.emptySpaceSkipping = false;
  auto a = RayCaster::Create(v, tf, on).value();
  auto b = RayCaster::Create(v, tf, off).value();
  Frame fa(cam), fb(cam);
  a->RenderFrame(&fa);
  b->RenderFrame(&fb);
  EXPECT_TRUE(SameFrame(fa, fb));
  EXPECT_LT(a->stats().samples * 2, b->stats().samples);
  EXPECT_GT(a->stats().emptySkips, 0u);
}

TEST(MacroCellGrid, EmptyCellDistancesAreChebyshevDistances) {
  const std::array<int, 3> n{11, 7, 5};
  std::vector<uint8_t> empty(n[0] * n[1] * n[2], 1);
  uint32_t state = 12345;
  for (auto& e : empty) e = (state = state * 1103515245u + 12345u) % 29 != 0;
  const std::vector<uint8_t> dist = EmptyCellDistances(n, empty);
  auto index = [&](int x, int y, int z) { return (z * n[1] + y) * n[0] + x; };
  for (int z = 0; z < n[2]; ++z)
    for (int y = 0; y < n[1]; ++y)
      for (int x = 0; x < n[0]; ++x) {
        int best = 255;  // brute force: the nearest non-empty cell
        for (int qz = 0; qz < n[2]; ++qz)
          for (int qy = 0; qy < n[1]; ++qy)
            for (int qx = 0; qx < n[0]; ++qx)
              if (!empty[index(qx, qy, qz)])
                best = std::min(best,
                                std::max({std::abs(qx - x), std::abs(qy - y), std::abs(qz - z)}));
        ASSERT_EQ(dist[index(x, y, z)], best) << x << " " << y << " " << z;
      }
  // Nothing visible: every cell says 255 (as far as a jump can tell).
  std::vector<uint8_t> none(empty.size(), 1);
  for (uint8_t d : EmptyCellDistances(n, none)) ASSERT_EQ(d, 255);
}

TEST(MacroCellGrid, VoxelOccupancyIsTheFootprintsVisibility) {
  VolumeGeometry g;
  g.dims = {70, 9, 6};  // rows of two words, far faces clamped
  Volume v = Volume::Allocate(g, ScalarType::kInt16).value();
  uint32_t state = 7;
  for (size_t i = 0; i < v.VoxelCount(); ++i)
    v.data<int16_t>()[i] = static_cast<int16_t>((state = state * 1103515245u + 12345u) >> 22);
  v.UpdateRange();
  VisibleBins bins{0.0f, 1.0f, std::vector<uint32_t>(1025, 0)};  // visible: bins 600..610
  for (int b = 0; b < 1024; ++b) bins.prefix[b + 1] = bins.prefix[b] + (b >= 600 && b <= 610);
  EXPECT_TRUE(bins.CanBeVisible(599.5f, 599.7f));  // interpolates towards bin 600
  EXPECT_FALSE(bins.CanBeVisible(611.0f, 900.0f));
  EXPECT_TRUE(bins.CanBeVisible(0.0f, 1000.0f));
  const MacroCellGrid grid(v);
  std::vector<uint8_t> emptyCell(grid.CellCount(), 0);
  emptyCell[1] = 1;  // macro cell (1, 0, 0): its voxel cells stay clear
  const VoxelOccupancy occupancy(v, grid, emptyCell, bins);
  int set = 0;
  for (int k = 0; k < g.dims[2]; ++k)
    for (int j = 0; j < g.dims[1]; ++j)
      for (int i = 0; i < g.dims[0]; ++i) {
        float lo = 1e30f, hi = -1e30f;
        for (int c = 0; c < 8; ++c) {
          const float x =
              v.At(std::min(i + (c & 1), g.dims[0] - 1), std::min(j + (c >> 1 & 1), g.dims[1] - 1),
                   std::min(k + (c >> 2), g.dims[2] - 1));
          lo = std::min(lo, x), hi = std::max(hi, x);
        }
        const bool inEmptyCell = i / 4 == 1 && j / 4 == 0 && k / 4 == 0;
        ASSERT_EQ(occupancy.Test(i, j, k), !inEmptyCell && bins.CanBeVisible(lo, hi))
            << i << " " << j << " " << k;
        set += occupancy.Test(i, j, k);
      }
  EXPECT_GT(set, 0);
  EXPECT_LT(set, g.dims[0] * g.dims[1] * g.dims[2]);
}

// Two small blobs in a large empty grid: rays cross tens of empty cells, which space leaping
// leaves in a few jumps. Every view, axis-aligned rays (zero direction components) and an eye
// inside the grid among them, must give the same bits as the walk without any skipping.
TEST(RayCaster, SpaceLeapingChangesNoBitFromAnyView) {
  VolumeGeometry g;
  g.dims = {120, 96, 80};
  g.spacing = {1.0, 1.25, 1.5};
  g.direction = ObliqueDirection();
  Volume v = Volume::Allocate(g, ScalarType::kUInt8).value();
  for (int z = 0; z < g.dims[2]; ++z)
    for (int y = 0; y < g.dims[1]; ++y)
      for (int x = 0; x < g.dims[0]; ++x) {
        const double a = std::hypot(x - 30, y - 40, z - 20), b = std::hypot(x - 90, y - 60, z - 55);
        v.Set(x, y, z, static_cast<uint8_t>(std::clamp(240 - 30 * std::min(a, b), 0.0, 255.0)));
      }
  v.UpdateRange();
  const TransferFunction tf = Opaque(120, true);
  RenderSettings off;
  off.emptySpaceSkipping = false;
  auto a = RayCaster::Create(v, tf, {}).value();
  auto b = RayCaster::Create(v, tf, off).value();
  const ibr::Vec3 c = v.geometry().WorldBounds().Center();
  const auto world = v.geometry().WorldFromVoxel();
  const std::vector<Camera> views = {
      LookAt(c + ibr::Vec3(0, -300, 0), c, 96, 80), LookAt(c + ibr::Vec3(300, 0, 0), c, 96, 80),
      LookAt(c + ibr::Vec3(0, 0, 300), c, 96, 80), LookAt(c + ibr::Vec3(-200, 150, -90), c, 96, 80),
      // From inside the grid, in its empty middle, towards the second blob.
      LookAt(world(ibr::Vec3(60, 48, 40)), world(ibr::Vec3(90, 60, 55)), 96, 80, 90)};
  for (const Camera& cam : views) {
    Frame fa(cam), fb(cam);
    a->stats().Reset();
    a->RenderFrame(&fa);
    b->RenderFrame(&fb);
    EXPECT_TRUE(SameFrame(fa, fb));
    int hits = 0;
    for (float d : fa.depth) hits += d != ibr::kBackgroundDepth;
    EXPECT_GT(hits, 20);
    // A ray crosses 20 to 45 cells here; leaping leaves the empty ones in a few jumps.
    EXPECT_LT(a->stats().emptySkips, 6 * a->stats().rays);
  }
}

// A volume of `type` with fine detail everywhere, its faces included (so some samples sit on
// the grid's outer layers and are shaded alone), on an oblique, anisotropic grid.
Volume Speckled(ScalarType type) {
  VolumeGeometry g;
  g.dims = {37, 29, 23};
  g.spacing = {0.9, 1.3, 1.7};
  g.direction = ObliqueDirection();
  Volume v = Volume::Allocate(g, type).value();
  uint32_t state = 2463534242u;
  for (int z = 0; z < g.dims[2]; ++z)
    for (int y = 0; y < g.dims[1]; ++y)
      for (int x = 0; x < g.dims[0]; ++x) {
        state ^= state << 13, state ^= state >> 17, state ^= state << 5;
        const double blob = 200 - 9 * std::hypot(x - 18, y - 14, 1.4 * (z - 11));
        const double value = std::clamp(blob, 0.0, 250.0) * (0.75 + 0.25 * (state % 1000) / 1e3);
        if (type == ScalarType::kUInt8) v.Set(x, y, z, static_cast<uint8_t>(value));
        if (type == ScalarType::kInt16) v.Set(x, y, z, static_cast<int16_t>(40 * value - 3000));
        if (type == ScalarType::kUInt16) v.Set(x, y, z, static_cast<uint16_t>(200 * value));
        if (type == ScalarType::kFloat32) v.Set(x, y, z, static_cast<float>(value / 7.0));
      }
  v.UpdateRange();
  return v;
}

// R_M's SIMD batches of samples give the one-at-a-time path's frames and counts bit for bit,
// for every scalar type, with and without shading, on every SIMD target this CPU runs.
TEST(RayCaster, SampleBatchesChangeNoBitAtAnySimdWidth) {
  for (ScalarType type :
       {ScalarType::kUInt8, ScalarType::kInt16, ScalarType::kUInt16, ScalarType::kFloat32}) {
    const Volume v = Speckled(type);
    const double lo = v.minValue(), span = v.maxValue() - v.minValue();
    const ibr::Vec3 c = v.geometry().WorldBounds().Center();
    const std::vector<Camera> views = {
        LookAt(c + ibr::Vec3(0, -120, 10), c, 48, 40),
        LookAt(c + ibr::Vec3(90, 60, -70), c, 48, 40),
        LookAt(c + ibr::Vec3(3, 2, 1), c + ibr::Vec3(0, 40, 0), 48, 40, 100)};  // inside
    for (bool shade : {true, false}) {
      TransferFunction tf;
      tf.opacity = {{lo + 0.3 * span, 0.0}, {lo + 0.6 * span, 0.4}, {lo + span, 0.9}};
      tf.color = {{lo, 1, 0.2, 0.1}, {lo + span, 0.3, 0.9, 1}};
      tf.shading.enabled = shade;
      RenderSettings one;
      one.sampleBatches = false;
      auto reference = RayCaster::Create(v, tf, one).value();
      for (int64_t target : hwy::SupportedAndGeneratedTargets()) {
        hwy::SetSupportedTargetsForTest(target);
        auto batched = RayCaster::Create(v, tf, {}).value();
        for (const Camera& cam : views) {
          Frame fa(cam), fb(cam);
          reference->stats().Reset();
          batched->stats().Reset();
          reference->RenderFrame(&fa);
          batched->RenderFrame(&fb);
          EXPECT_TRUE(SameFrame(fa, fb)) << ScalarTypeName(type) << " " << hwy::TargetName(target);
          EXPECT_EQ(reference->stats().samples, batched->stats().samples);
          EXPECT_EQ(reference->stats().shadedSamples, batched->stats().shadedSamples);
          int hits = 0;
          for (float d : fb.depth) hits += d != ibr::kBackgroundDepth;
          EXPECT_GT(hits, 100);
        }
      }
      hwy::SetSupportedTargetsForTest(0);
    }
  }
}

// With a sample distance of a twentieth of a voxel, one macro cell holds up to about 80 lattice
// points, so a span outgrows what one call locates (LatticeBatch::kSize): the batches still give
// the one-at-a-time path's frames and counts.
TEST(RayCaster, SampleBatchesChangeNoBitWhenASpanOutgrowsOneLocatedBatch) {
  for (ScalarType type : {ScalarType::kUInt8, ScalarType::kInt16}) {
    const Volume v = Speckled(type);
    const double lo = v.minValue(), span = v.maxValue() - v.minValue();
    const ibr::Vec3 c = v.geometry().WorldBounds().Center();
    TransferFunction tf;  // thin: rays cross many cells before they are opaque
    tf.opacity = {{lo + 0.3 * span, 0.0}, {lo + span, 0.05}};
    tf.color = {{lo, 1, 0.2, 0.1}, {lo + span, 0.3, 0.9, 1}};
    tf.shading.enabled = true;
    RenderSettings one, batches;
    one.sampleDistance = batches.sampleDistance = 0.045;
    one.sampleBatches = false;
    auto reference = RayCaster::Create(v, tf, one).value();
    auto batched = RayCaster::Create(v, tf, batches).value();
    const Camera cam = LookAt(c + ibr::Vec3(0, -120, 10), c, 40, 32);
    Frame fa(cam), fb(cam);
    reference->RenderFrame(&fa);
    batched->RenderFrame(&fb);
    EXPECT_TRUE(SameFrame(fa, fb)) << ScalarTypeName(type);
    EXPECT_EQ(reference->stats().samples, batched->stats().samples);
    EXPECT_EQ(reference->stats().shadedSamples, batched->stats().shadedSamples);
    // Long spans really happen: more than 32 samples a ray on average.
    EXPECT_GT(batched->stats().samples, 32 * batched->stats().rays / 2);
  }
}

// One 2 mm voxel of value 200 at the origin.
Volume OneVoxel() {
  VolumeGeometry g;
  g.dims = {1, 1, 1};
  g.spacing = {2, 2, 2};
  Volume v = Volume::Allocate(g, ScalarType::kUInt8).value();
  v.Set(0, 0, 0, 200);
  v.UpdateRange();
  return v;
}

// 16^3 floats, every fifth NaN.
Volume WithNans() {
  VolumeGeometry g;
  g.dims = {16, 16, 16};
  Volume v = Volume::Allocate(g, ScalarType::kFloat32).value();
  for (size_t i = 0; i < v.VoxelCount(); ++i)
    v.data<float>()[i] = (i % 5 == 0) ? std::nanf("") : static_cast<float>(i % 100);
  return v;
}

// The same frame, front plane included; samples and shaded samples counted alike.
void ExpectEntryDepthsExact(const Volume& v, const TransferFunction& tf, const Camera& cam,
                            const std::string& what, uint64_t* emptyRays) {
  RenderSettings off;
  off.entryDepths = false;
  auto reference = RayCaster::Create(v, tf, off).value();
  auto entries = RayCaster::Create(v, tf, {}).value();
  Frame fa(cam), fb(cam);
  fa.front.assign(fa.PixelCount(), 0.0f);
  fb.front.assign(fb.PixelCount(), 0.0f);
  reference->RenderFrame(&fa);
  entries->RenderFrame(&fb);
  EXPECT_TRUE(SameFrame(fa, fb)) << what;
  EXPECT_EQ(std::memcmp(fa.front.data(), fb.front.data(), fa.front.size() * sizeof(float)), 0)
      << what;
  EXPECT_EQ(reference->stats().samples, entries->stats().samples) << what;
  EXPECT_EQ(reference->stats().shadedSamples, entries->stats().shadedSamples) << what;
  EXPECT_EQ(reference->stats().emptyRays, 0u) << what;
  *emptyRays += entries->stats().emptyRays;
}

// Rays started at the entry depths of the non-empty macro cells' boxes, and rays no box covers
// left as background, give every bit the reference gives: oblique, anisotropic and sheared
// grids, sparse and dense volumes, views from outside along and off the axes, grazing a face,
// from inside (empty and non-empty space), turned away, tiny and huge fields of view, pixels
// larger than voxels, a one-voxel volume, NaN in float data. From outside they start later.
TEST(RayCaster, EntryDepthsChangeNoBit) {
  const Volume head = Head(40);
  PhantomSpec shearedSpec;
  shearedSpec.kind = PhantomKind::kHead;
  shearedSpec.dims = {36, 30, 24};
  shearedSpec.spacing = {6.0, 7.0, 9.0};
  shearedSpec.direction = ShearedDirection();
  const Volume sheared = MakePhantom(shearedSpec).value();
  const Volume voxel = OneVoxel();
  Volume nan = WithNans();
  nan.UpdateRange();
  const Volume speckled8 = Speckled(ScalarType::kUInt8), speckledF = Speckled(ScalarType::kFloat32);
  struct Scene {
    const Volume* v;
    TransferFunction tf;
    std::string name;
  };
  auto relative = [](double from, double opacity) {
    TransferFunction tf;
    tf.relative = true;
    tf.opacity = {{from, 0.0}, {from + 0.1, opacity}, {1.0, opacity}};
    tf.color = {{0, 1, 0.5, 0.2}, {1, 0.2, 0.6, 1}};
    return tf;
  };
  const std::vector<Scene> scenes = {
      {&head, PresetTransferFunction("ct-bone").value(), "head ct-bone"},
      {&head, PresetTransferFunction("ct-skin").value(), "head ct-skin"},
      {&sheared, PresetTransferFunction("ct-bone").value(), "sheared ct-bone"},
      {&speckled8, relative(0.5, 0.3), "speckled uint8"},
      {&speckledF, relative(0.7, 0.9), "speckled float"},
      {&voxel, Opaque(100, true), "one voxel"},
      {&nan, relative(0.3, 0.3), "nan"}};
  for (const Scene& scene : scenes) {
    uint64_t emptyRays = 0;
    const ibr::Box3 b = scene.v->geometry().WorldBounds();
    const ibr::Vec3 c = b.Center();
    const double r = std::max(b.Radius(), 1.0);
    const std::vector<std::pair<Camera, std::string>> views = {
        {LookAt(c + ibr::Vec3(0, -3 * r, 0), c, 40, 32), "axis"},
        {LookAt(c + ibr::Vec3(2 * r, 1.5 * r, -1.2 * r), c, 40, 32), "oblique"},
        {LookAt(c + ibr::Vec3(0, 0, 4 * r), c, 32, 32, 30, {0, 1, 0}), "from above"},
        {LookAt(ibr::Vec3(b.lo.x - 0.01, c.y, c.z) + ibr::Vec3(0, -3 * r, 0),
                ibr::Vec3(b.lo.x - 0.01, c.y, c.z), 32, 32),
         "grazing a face"},
        {LookAt(c + ibr::Vec3(0, -3 * r, 0), c + ibr::Vec3(0, -6 * r, 0), 24, 24), "turned away"},
        {LookAt(c + ibr::Vec3(0.1 * r, -0.05 * r, 0.02 * r), c + ibr::Vec3(0, r, 0), 32, 32, 100),
         "inside"},
        {LookAt(c + ibr::Vec3(0, -1.2 * r, 0), c, 32, 32, 170), "huge field of view"},
        {LookAt(c + ibr::Vec3(0, -20 * r, 0), c, 32, 32, 0.5), "tiny field of view"},
        {LookAt(c + ibr::Vec3(r, -3 * r, r), c, 6, 5), "pixels larger than voxels"}};
    for (const auto& [cam, view] : views)
      ExpectEntryDepthsExact(*scene.v, scene.tf, cam, scene.name + ", " + view, &emptyRays);
    // Rays no box covers took no step: at least the turned-away view's 24 x 24 (the one voxel
    // fills the other views), and a quarter of the rays (measured: 2528-5292 of 8512).
    EXPECT_GT(emptyRays, scene.v == &voxel ? 575u : 2000u) << scene.name;
  }
}

TEST(RayCaster, CameraInsideTheVolumeIsFinite) {
  Volume v = Head();
  TransferFunction tf = PresetTransferFunction("ct-bone").value();
  Frame f = Render(v, tf, LookAt({0, 0, 0}, {0, -10, 0}, 48, 48, 90));
  int hits = 0;
  for (float d : f.depth) {
    ASSERT_FALSE(std::isnan(d));
    ASSERT_GT(d, 0);
    hits += d != ibr::kBackgroundDepth;
  }
  EXPECT_GT(hits, 48 * 48 / 2);  // the skull surrounds the eye
}

TEST(RayCaster, OneVoxelVolumeIsACube) {
  const Volume v = OneVoxel();
  TransferFunction tf;
  tf.opacity = {{0, 1}, {255, 1}};
  RenderSettings s;
  s.sampleDistance = 0.01;
  Frame f = Render(v, tf, LookAt({0, -10, 0}, {0, 0, 0}, 9, 9, 20), s);
  // The cell spans [-1, 1] mm: the centre ray meets its face at depth 9.
  EXPECT_NEAR(f.depth[4 * 9 + 4], 9.0, 0.01);
  EXPECT_EQ(f.depth[0], ibr::kBackgroundDepth);
}

TEST(RayCaster, NanInFloatDataRendersFinite) {
  Volume v = WithNans();
  EXPECT_GT(v.UpdateRange(), 0u);
  TransferFunction tf;
  tf.relative = true;
  tf.opacity = {{0, 0}, {1, 0.3}};
  Frame f = Render(v, tf, LookAt({7.5, -40, 7.5}, {7.5, 7.5, 7.5}, 16, 16));
  for (float d : f.depth) ASSERT_FALSE(std::isnan(d));
  EXPECT_NE(f.depth[8 * 16 + 8], ibr::kBackgroundDepth);
}

TEST(RayCaster, SceneLightDiffersFromCameraLight) {
  Volume v = Head();
  TransferFunction tf = PresetTransferFunction("ct-skin").value();
  Camera cam = LookAt({300, -300, 100}, {0, 0, 0}, 48, 48);
  RenderSettings scene, camera;
  camera.light = LightMode::kCamera;
  EXPECT_FALSE(SameFrame(Render(v, tf, cam, scene), Render(v, tf, cam, camera)));
}

TEST(RayCaster, RejectsBadSettings) {
  Volume v = Head(16);
  TransferFunction tf = PresetTransferFunction("ct-skin").value();
  RenderSettings s;
  s.sampleDistance = -1;
  EXPECT_FALSE(RayCaster::Create(v, tf, s).ok());
  s = {};
  s.depthOpacity = 0;
  EXPECT_FALSE(RayCaster::Create(v, tf, s).ok());
  tf.opacity.clear();
  EXPECT_FALSE(RayCaster::Create(v, tf, {}).ok());
}

}  // namespace
}  // namespace vol
