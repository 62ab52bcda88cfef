// R_M, the model renderer: a CPU volume ray caster over all cores (docs/renderer.md).
#pragma once

#include <atomic>
#include <memory>
#include <vector>

#include "ibr/model_renderer.h"
#include "volume/entry_depths.h"
#include "volume/macro_cell_grid.h"
#include "volume/sample_batch.h"
#include "volume/surface_tracer.h"
#include "volume/transfer_function.h"
#include "volume/volume.h"

namespace vol {

enum class LightMode { kScene, kCamera };

struct RenderSettings {
  // Distance between samples along a ray, mm; 0: half the smallest voxel spacing.
  double sampleDistance = 0.0;
  // The default light is fixed to the scene: prediction reuses colours across views, so
  // view-dependent shading costs accuracy (DESIGN.md rule 6).
  LightMode light = LightMode::kScene;
  Vec3 sceneLight{0.4, -0.8, 0.45};  // world direction towards the light (LPS: anterior-superior)
  Vec3 background{0, 0, 0};          // rgb in [0, 1]
  double depthOpacity = 0.5;         // depth is where accumulated opacity first reaches this
  double terminationOpacity = 0.99;  // early ray termination
  bool emptySpaceSkipping = true;
  // Shade a ray's samples in SIMD batches (the same bits as one at a time; off: the reference).
  bool sampleBatches = true;
  // Start each ray of a full frame where the boxes of the non-empty macro cells put its first
  // possible sample, and leave a ray they do not cover as background (volume/entry_depths.h;
  // the same bits; off: the reference). Not with surfaces.
  bool entryDepths = true;
};

struct RenderStats {
  // emptySkips: how often a ray left empty space, one macro cell or a leap over many;
  // emptyRays: rays of full frames no non-empty cell's box covers (RenderSettings::entryDepths),
  // background without a step.
  std::atomic<uint64_t> rays{0}, samples{0}, shadedSamples{0}, emptySkips{0}, emptyRays{0};
  void Reset() { rays = samples = shadedSamples = emptySkips = emptyRays = 0; }
};

class RayCaster final : public ibr::ModelRenderer {
 public:
  // Fails kInvalidArgument on an invalid transfer function or settings. The volume must outlive
  // the renderer. With `surfaces`, their triangles are rendered with the volume: a ray's samples
  // stop at each surface it meets, the surface is composited (its opacity; shaded two-sided by
  // the scene light with the transfer function's ambient and diffuse terms) and, below the
  // termination opacity, the ray goes on to the next; frames then carry an object id per pixel.
  static ibr::StatusOr<std::unique_ptr<RayCaster>> Create(
      const Volume& volume, const TransferFunction& tf, const RenderSettings& settings,
      std::shared_ptr<const SurfaceTracer> surfaces = nullptr);

  void RenderFrame(ibr::Frame* frame) const override;
  void RenderPixels(std::span<const ibr::PixelRequest> pixels, ibr::Frame* frame) const override;
  ibr::Rgba8 background() const override;

  const RenderSettings& settings() const { return settings_; }
  double sampleDistance() const { return sampleDistance_; }
  RenderStats& stats() const { return stats_; }
  // World box holding every sample that can contribute under this transfer function (empty
  // when nothing is visible): the scene's bounding volume for R_I.
  const Box3& visibleBounds() const { return visibleBounds_; }
  const SurfaceTracer* surfaces() const { return surfaces_.get(); }
  // Memory of the acceleration structures (macro-cell grid, empty flags, lookup table).
  size_t AccelerationBytes() const;

  struct Lut {
    static constexpr int kSize = 4096;
    float lo = 0, scale = 0;  // bin = (value - lo) * scale
    std::vector<float> rgba;  // kSize entries of r, g, b, step-corrected alpha
  };

 private:
  RayCaster(const Volume& volume, const TransferFunction& tf, const RenderSettings& settings);
  template <typename T>
  void RenderTile(const T* data, int x0, int x1, int y0, int y1, const float* entry,
                  ibr::Frame* frame) const;
  // One ray from the camera's eye along dirWorld (Camera::RayDirection of its pixel's centre).
  template <typename T>
  void CastRay(const T* data, const ibr::Camera& camera, const ibr::Vec3& dirWorld,
               float startDepth, ibr::Rgba8* color, float* depth, float* front, uint16_t* objectId,
               uint64_t counters[3]) const;
  // The samples k..kEnd of a ray and, with surfaces, every surface between them in depth order.
  template <typename MarchFn, typename SurfaceFn>
  void MarchWithSurfaces(const Vec3& eye, const Vec3& dirWorld, double dt, double startDepth,
                         int64_t k, int64_t kEnd, MarchFn& march, SurfaceFn& addSurface) const;
  template <typename SpanFn>
  [[gnu::always_inline]] inline void MarchMacroCells(const Vec3& o, const Vec3& d, double dt,
                                                     int64_t k, int64_t kEnd, SpanFn& sampleSpan,
                                                     uint64_t* skips) const;

  const Volume& volume_;
  TransferFunction tf_;  // resolved to data values
  RenderSettings settings_;
  double sampleDistance_;
  Affine3 voxelFromWorld_;
  Mat3 worldGradientFromVoxelGradient_;
  MacroCellGrid grid_;
  VoxelOccupancy occupancy_;       // empty when skipping is off
  bool batched_ = false;           // samples in SIMD batches (volume/sample_batch.h)
  BatchShading batchShading_;      // what every batch shares
  std::vector<uint8_t> cellLeap_;  // per macro cell: 0 non-empty, else EmptyCellDistances()
  std::unique_ptr<EntryDepths> entryDepths_;  // null: rays start where they enter the grid
  Lut lut_;
  Box3 visibleBounds_;
  std::shared_ptr<const SurfaceTracer> surfaces_;  // null: the volume alone
  mutable RenderStats stats_;
};

}  // namespace vol
