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

// Space leaping over empty cells: for each cell of a `cells` grid, 0 when !empty[cell], else
// the Chebyshev distance in cells (at most 255) to the nearest non-empty cell, so every cell
// closer than that is empty too. A ray in an empty cell at distance D may jump to where it
// leaves the cube of cells within D - 1 of it. Exact (a 26-neighbour chamfer, forward and
// backward); cells outside the grid count as empty.
std::vector<uint8_t> EmptyCellDistances(const std::array<int, 3>& cells,
                                        const std::vector<uint8_t>& empty);

}  // namespace vol
