// Min/max of the voxels under each macro cell, for empty-space skipping in R_M.
#pragma once

#include <vector>

#include "volume/volume.h"

namespace vol {

// Cell (cx, cy, cz) covers the trilinear footprint of every sample whose clamped voxel
// coordinate x satisfies floor(x) / kSize == cx: voxels [kSize*cx, kSize*cx + kSize] (clamped),
// so a sample's interpolated value always lies within its cell's [min, max].
class MacroCellGrid {
 public:
  static constexpr int kSize = 4;
  explicit MacroCellGrid(const Volume& volume);
  const std::array<int, 3>& cells() const { return cells_; }
  size_t CellCount() const { return min_.size(); }
  float Min(size_t cell) const { return min_[cell]; }
  float Max(size_t cell) const { return max_[cell]; }
  size_t ByteSize() const { return (min_.size() + max_.size()) * sizeof(float); }

 private:
  std::array<int, 3> cells_{};
  std::vector<float> min_, max_;
};

}  // namespace vol
