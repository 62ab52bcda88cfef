// R_I's steps 1-3 (docs/prediction.md) for the rays of one target row at once: each ray clipped
// to the scene's bounding box and to the front of the reference camera, projected into the
// reference image and clipped to it. SIMD lanes through Highway (runtime dispatch); every lane
// does the IEEE operations of ImageBasedRenderer's one-ray form in the same order (no fused
// multiply-add), so the result is the same bit for bit on any target and vector width.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace ibr {

// The rays are padded to a multiple of this (the widest lane count, AVX-512's 8 doubles, x2).
inline constexpr size_t kRayPadding = 16;

// What the rays of a target camera and a reference share.
struct RayProjection {
  const double* column[3];  // per column (padded): forward() + RayOffsetX, x, y and z
  double row[3];            // the row's RayOffsetY
  double eye[3], zE;        // the target eye; its reference depth
  double lo[3], hi[3];      // the scene's bounding box
  double refEye[3], refForward[3], refRight[3], refUp[3];
  double tanHalfFovX, tanHalfFovY, refWidth, refHeight, nearDepth;
};

// Per ray of a row (padded length): what steps 1-3 decided and, for kWalk, the segment to walk.
struct ProjectedRow {
  enum Decision : uint8_t { kWalk = 0, kMiss = 1, kUnseenStart = 2 };
  std::vector<double> decision;  // a Decision, as a double
  std::vector<double> tA, tB;    // the box clip's [tA, tB] (tA: the unseen start's hint)
  std::vector<double> ta, tb;    // the part in front of the reference camera
  std::vector<double> zD;        // the ray direction's reference depth
  std::vector<double> xa, ya, xb, yb, s0, s1, invZa, invZb;
  void Resize(size_t n);
};

// Steps 1-3 for `n` rays (a multiple of kRayPadding).
void ProjectRow(const RayProjection& p, size_t n, ProjectedRow* out);

}  // namespace ibr
