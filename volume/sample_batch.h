// R_M's samples in batches: where up to SampleBatch::kSize lattice points of one ray fall, and
// their interpolation, transfer function and gradient shading, in SIMD lanes (Highway, the
// target chosen at run time). Every lane does the scalar sample's float operations in its order
// (no contraction), so a batch gives the one-at-a-time path's values bit for bit at any SIMD
// width (docs/renderer.md, "Samples in SIMD batches").
#pragma once

#include <cstdint>

namespace vol {

struct SampleBatch {
  static constexpr int kSize = 8;
  // In: the 32 voxels a shaded sample reads (Gradient()'s interior), lane-minor: the cell's
  // corners (4 z + 2 y + x), then the ends of the x lines through them (8 + 2 (2 z + y) + e,
  // e = 0 at x = -1, 1 at x = 2), of the y lines (16 + 2 (2 z + x) + e) and of the z lines
  // (24 + 2 (2 y + x) + e); the corners alone when there is no gradient. And the fractions.
  alignas(64) float voxel[32][kSize];
  // Or (BatchShading::packing) the same voxels as they lie in memory, in little-endian words.
  // 8-bit: 12 words of x = -1..2: the x lines at (y, z) (2 z + y), the y lines' ends at z = u
  // (4 + 2 u + e, e = 0 at y = -1, 1 at y = 2), the z lines' ends at y = u (8 + 2 u + e).
  // 16-bit: the x lines as two words each (x = -1, 0 at 2 (2 z + y), x = 1, 2 after it), the
  // y and z lines' ends as one word of x = 0, 1 (8 + 2 u + e and 12 + 2 u + e).
  alignas(64) int32_t packed[16][kSize];
  alignas(64) float fx[kSize], fy[kSize], fz[kSize];  // the sample's fractions in its cell
  // Out: step-corrected opacity (not > 0: transparent, the colour undefined) and colour.
  alignas(64) float alpha[kSize], r[kSize], g[kSize], b[kSize];
};

// What every batch of a renderer shares: the lookup table (RayCaster::Lut) and the shading
// terms but the light.
struct BatchShading {
  const float* lut = nullptr;  // lutSize entries of r, g, b, alpha
  int lutSize = 0;
  float lutLo = 0, lutScale = 0;
  bool gradient = false;  // shade from the gradient (else the colour is the table's)
  enum class Packing { kNone, kUInt8, kInt16, kUInt16 };
  Packing packing = Packing::kNone;  // kNone: SampleBatch::voxel, else SampleBatch::packed
  float ambient = 0, diffuse = 0;
  float G[9] = {};  // world gradient from voxel gradient, row-major
};

// Where up to LatticeBatch::kSize lattice points of a ray fall (LocateSampleBatch's out).
struct LatticeBatch {
  static constexpr int kSize = 32;
  alignas(64) int32_t i[kSize], j[kSize], k[kSize];   // the cell
  alignas(64) int32_t word[kSize], bit[kSize];        // its occupancy bit (VoxelOccupancy)
  alignas(64) float fx[kSize], fy[kSize], fz[kSize];  // the fractions in it
};

// Where the lattice points first, first + 1, ... (count <= LatticeBatch::kSize) of the ray
// o + t d (voxel space, t = k dt) fall, as Locate() in ray_caster.cc finds them: the cell and
// fractions of the position clamped to [0, top], the cell's occupancy bit (bit `bit` of word
// `word`, VoxelOccupancy's layout of `rowWords` words a row); returns the lanes whose shaded
// sample is interior as bits: its 32 voxels inside the grid of n voxels, one voxel in from the
// lower faces and two from the upper (Gradient()'s interior in ray_caster.cc; the others are
// sampled one at a time).
struct BatchRay {
  double o[3], d[3], top[3], dt;
  int32_t n[3], rowWords;
};
uint32_t LocateSampleBatch(const BatchRay& ray, int64_t first, int count, LatticeBatch* batch);

// Fills alpha, r, g, b of the lanes below `count` (and perhaps of some above), lit from the
// world direction `light` (unit; the ray's, as RayShading has it).
void ShadeSampleBatch(const BatchShading& shading, const float light[3], int count,
                      SampleBatch* batch);

}  // namespace vol
