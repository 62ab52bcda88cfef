// R_I, the image-based renderer: predicts a target view pixel by pixel from an I-frame by
// walking each view ray along its projection in the I-frame (paper section 3, DESIGN.md 1-2).
#pragma once

#include <atomic>
#include <cstdint>
#include <vector>

#include "ibr/frame.h"
#include "ibr/vec.h"

namespace ibr {

// The paper's three confidence classes.
enum class PixelClass : uint8_t { kDefiniteHit = 0, kDefiniteMiss = 1, kPossibleHit = 2 };

struct PredictionSettings {
  // Two neighbouring I-frame samples are connected when their depths differ by less than this
  // (world mm along the reference view axis). One voxel by default: set it from the volume.
  double concavityThreshold = 1.0;
  Rgba8 background{0, 0, 0, 0};  // colour of a definite miss (the renderer's background)
};

// The extracted image I_E: a class per pixel, colour and depth where R_I decided, and for a
// possible hit the target-camera depth where the walk suggests R_M start searching.
struct ExtractedImage {
  Frame frame;
  std::vector<PixelClass> classes;
  std::vector<float> hints;
  ExtractedImage(const ExtractedImage&) = default;
  ExtractedImage& operator=(const ExtractedImage&) = default;
  ExtractedImage(ExtractedImage&&) = default;
  ExtractedImage& operator=(ExtractedImage&&) = default;
  explicit ExtractedImage(const Camera& camera)
      : frame(camera), classes(frame.PixelCount()), hints(frame.PixelCount(), 0.0f) {}
};

struct PredictionStats {
  std::atomic<uint64_t> pixels[3] = {0, 0, 0};  // by PixelClass
  std::atomic<uint64_t> walkSteps{0};
  void Reset() {
    for (auto& p : pixels) p = 0;
    walkSteps = 0;
  }
};

class ImageBasedRenderer {
 public:
  // `bounds` is the scene's bounding volume in world space. The I-frame must outlive this.
  ImageBasedRenderer(const Frame& iframe, const Box3& bounds, const PredictionSettings& settings);

  // Classifies every pixel of `out->frame.camera` and fills hits and misses. Each pixel's result
  // depends only on the I-frame, the cameras and the settings: the same at any thread count
  // and, built with -ffp-contract=off and no fast-math, on any machine.
  void Extract(ExtractedImage* out, PredictionStats* stats = nullptr) const;

  const Frame& iframe() const { return iframe_; }
  const PredictionSettings& settings() const { return settings_; }

 private:
  struct Result {
    PixelClass cls;
    Rgba8 color;
    float depth;
    float hint;
  };
  Result PredictPixel(const Camera& target, int x, int y, uint64_t* steps) const;
  template <typename TargetDepth>
  Result InterpolateHit(int pixel, double qx, double qy, double threshold,
                        TargetDepth targetDepth) const;

  const Frame& iframe_;
  Box3 bounds_;
  PredictionSettings settings_;
  double nearDepth_;
  // Per I-frame pixel: 1 / depth (0 for background), and 1 / the nearer neighbour's depth where
  // a guard applies (0 elsewhere).
  std::vector<float> invDepth_, invGuard_;  // the reference camera's near plane (camera depth)
};

}  // namespace ibr
