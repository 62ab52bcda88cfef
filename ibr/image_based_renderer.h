// R_I, the image-based renderer: predicts a target view pixel by pixel from an I-frame by
// walking each view ray along its projection in the I-frame (paper section 3, DESIGN.md 1-2).
#pragma once

#include <atomic>
#include <cstdint>
#include <vector>

#include "ibr/frame.h"
#include "ibr/status.h"
#include "ibr/vec.h"

namespace ibr {

struct ProjectedRow;

// The paper's three confidence classes.
enum class PixelClass : uint8_t { kDefiniteHit = 0, kDefiniteMiss = 1, kPossibleHit = 2 };

// Why R_I called a pixel a possible hit (kNone for the other classes), in the order the walk
// tests them (docs/prediction.md).
enum class PossibleHitRule : uint8_t {
  kNone = 0,
  kUnseenStart,  // the ray's first part lies behind the reference camera or outside the image
  kBehindFirst,  // behind the stored depth at the first pixel: a surface it was never in front of
  kUnconnected,  // crossing between two samples that are not connected
  kGuard,        // behind a nearer, unconnected neighbour's depth off the pixel's centre
  kLeavesImage,  // leaves the image (or meets the reference near plane) inside the scene
  kFront,        // would be a miss, but passed through matter the I-frame saw in front of its depth
  kCount
};
const char* PossibleHitRuleName(PossibleHitRule rule);

// When two neighbouring I-frame samples are joined by a surface (a definite hit may interpolate
// between them): kPaper, the paper's literal test, their depths differ by less than the
// concavity threshold; kSurface also joins them when the gap continues the local surface: each
// sample, extrapolated in inverse depth (linear across the image for a plane) from the two on
// the other's far side, lands within the threshold, from both sides. A steep smooth surface is
// not a discontinuity (DESIGN.md rule 2); a step with one in-between sample still is.
enum class Connectivity : uint8_t { kPaper = 0, kSurface = 1 };

struct PredictionSettings {
  // Two neighbouring I-frame samples are connected when their depths differ by less than this
  // (world mm along the reference view axis). One voxel by default: set it from the volume.
  double concavityThreshold = 1.0;
  Rgba8 background{0, 0, 0, 0};  // colour of a definite miss (the renderer's background)
  Connectivity connectivity = Connectivity::kPaper;
  // The I-frame carries a front plane (Frame::front, where each ray first met anything
  // visible): a ray that would be a definite miss but passed behind a sample's front (one
  // threshold nearer beside a discontinuity or the image border, and a nearer unconnected
  // neighbour's front one threshold nearer) is a possible hit (kFront): the faint matter in
  // front of the depth surface is seen by a grazing ray. Without Frame::front, the depth.
  bool frontRule = false;
  // The silhouette guard (kGuard). Off, the walk goes on past a nearer unconnected neighbour's
  // depth and decides as it would without it: a likely answer, not a certain one, for a coding
  // that only predicts (the video coding's warp; never the paper's exact residual).
  bool silhouetteGuard = true;
  // The I-frames carry object ids (Frame::objectId: a scene with surfaces): neighbouring
  // samples of different objects are never connected, as the paper defines connectivity.
  bool objectIds = false;
  // The walk skips each block of I-frame pixels (8, 32 or 128 on a side) that the line crosses
  // entirely in front of every stored depth (and front and guard depth): a max pyramid of
  // inverse depths, built with the planes. Exactly the pixel-by-pixel walk's classes, colours,
  // depths and hints, in fewer steps; off, the pixel-by-pixel walk (what tests compare with).
  bool skipFreeBlocks = true;
  // Steps 1-3 (clip and project each ray) for a row of pixels at once in SIMD lanes
  // (ibr/ray_projection.h), bit for bit the one-ray form; off, one ray at a time (what tests
  // compare with).
  bool vectorProjection = true;
};

// The rules as a stream header's byte carries them (docs/format.md): bit 0 kSurface, bit 1 the
// front rule, bit 2 object ids. 0, the paper's rules, is what every archive before these rules
// holds.
uint8_t PredictionRuleBits(const PredictionSettings& settings);
Status SetPredictionRuleBits(uint8_t bits, PredictionSettings* settings);  // kCorrupt: unknown

// The extracted image I_E: a class per pixel, colour and depth where R_I decided, and for a
// possible hit the target-camera depth where the walk suggests R_M start searching.
struct ExtractedImage {
  Frame frame;
  std::vector<PixelClass> classes;
  std::vector<PossibleHitRule> rules;  // why, for each possible hit
  std::vector<float> hints;
  ExtractedImage(const ExtractedImage&) = default;
  ExtractedImage& operator=(const ExtractedImage&) = default;
  ExtractedImage(ExtractedImage&&) = default;
  ExtractedImage& operator=(ExtractedImage&&) = default;
  explicit ExtractedImage(const Camera& camera)
      : frame(camera),
        classes(frame.PixelCount()),
        rules(frame.PixelCount(), PossibleHitRule::kNone),
        hints(frame.PixelCount(), 0.0f) {}
};

struct PredictionStats {
  std::atomic<uint64_t> pixels[3] = {0, 0, 0};  // by PixelClass
  std::atomic<uint64_t> possibleByRule[static_cast<int>(PossibleHitRule::kCount)] = {};
  std::atomic<uint64_t> walkSteps{0};
  void Reset() {
    for (auto& p : pixels) p = 0;
    for (auto& p : possibleByRule) p = 0;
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
  // Predicts again only the pixels `out` holds as possible hits (from another reference) and
  // takes this I-frame's decision wherever it makes one; `out`'s other pixels are kept. Adds only
  // walk steps to `stats` (the caller counts the merged classes: ExtractFromReferences).
  void Refine(ExtractedImage* out, PredictionStats* stats = nullptr) const;

  const Frame& iframe() const { return iframe_; }
  const PredictionSettings& settings() const { return settings_; }

 private:
  struct Result {
    PixelClass cls;
    Rgba8 color;
    float depth;
    float hint;
    PossibleHitRule rule = PossibleHitRule::kNone;
  };
  // Whether I-frame pixel `p` is connected to its neighbour at (dx, dy), |dx|, |dy| <= 1.
  bool Connected(int p, int dx, int dy) const;
  void BuildPlanes(const Frame& iframe);
  const uint16_t* ObjectIds(const Frame& iframe) const;  // null: connectivity ignores ids
  struct Segment;
  struct Dda;
  enum class Skip : uint8_t { kNone, kSkipped, kEnd };
  Skip SkipFreeBlock(Dda* dda) const;
  void BuildPyramid();
  static Result Possible(double hint, PossibleHitRule rule);
  struct TargetRays;
  Result PredictPixel(const TargetRays& rays, int x, int y, uint64_t* steps) const;
  // The same from ProjectRow's steps 1-3 for the pixel's row (vectorProjection).
  Result PredictProjected(const ProjectedRow& row, size_t x, double zE, uint64_t* steps) const;
  bool ProjectRay(const TargetRays& rays, int x, int y, Segment* seg, Result* decided) const;
  Result Walk(const Segment& seg, uint64_t* steps) const;
  Result WalkEnd(const Segment& seg, bool reachedEnd, bool touchedFront) const;
  Result CrossBorder(const Segment& seg, int prevPixel, int pixel, double invIn) const;
  template <typename TargetDepth>
  Result InterpolateHit(int pixel, double qx, double qy, TargetDepth targetDepth) const;

  const Frame& iframe_;
  Box3 bounds_;
  PredictionSettings settings_;
  double nearDepth_;
  // Per I-frame pixel: 1 / depth (0 for background); 1 / the nearer neighbour's depth where a
  // guard applies (0 elsewhere); with the front rule, 1 / the depth a passing ray must stay in
  // front of to be a miss; and a bit per neighbour (kNeighbours order) that is connected.
  std::vector<float> invDepth_, invGuard_, invFront_;
  std::vector<uint8_t> links_;
  // The max pyramid (skipFreeBlocks): per block of 2^kBlockShift[l] pixels on a side, the
  // largest inverse depth a passing ray must stay above (depth, front, guard) in it.
  static constexpr int kLevels = 3;
  static constexpr int kBlockShift[kLevels] = {3, 5, 7};
  std::vector<float> blockMax_[kLevels];
  int blocksX_[kLevels] = {};
};

}  // namespace ibr
