// Min/max of the voxels under each macro cell, for empty-space skipping in R_M.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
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
  // Cell c's extent along axis a (voxel coordinates) as the macro-cell walk assigns samples to
  // it: interior faces at multiples of kSize, the outer faces at -0.5 and n - 0.5.
  double CellLo(int c) const { return c == 0 ? -0.5 : static_cast<double>(c) * kSize; }
  double CellHi(int a, int c) const {
    return c == cells_[a] - 1 ? dims_[a] - 0.5 : (c + 1.0) * kSize;
  }
  // CellHi(a, c) (step > 0) or CellLo(c) (step < 0) for c = 0..cells()[a] - 1, as a table: the
  // face through which a ray with that step along axis a leaves cell c.
  const double* ExitFaces(int a, int step) const {
    return step > 0 ? hiFaces_[a].data() : loFaces_[a].data();
  }
  size_t CellCount() const { return min_.size(); }
  float Min(size_t cell) const { return min_[cell]; }
  float Max(size_t cell) const { return max_[cell]; }
  size_t ByteSize() const { return (min_.size() + max_.size()) * sizeof(float); }

 private:
  std::array<int, 3> cells_{}, dims_{};
  std::vector<float> min_, max_;
  std::array<std::vector<double>, 3> hiFaces_, loFaces_;
};

// Space leaping over empty cells: for each cell of a `cells` grid, 0 when !empty[cell], else
// the Chebyshev distance in cells (at most 255) to the nearest non-empty cell, so every cell
// closer than that is empty too. A ray in an empty cell at distance D may jump to where it
// leaves the cube of cells within D - 1 of it. Exact (a 26-neighbour chamfer, forward and
// backward); cells outside the grid count as empty.
// Which value ranges a transfer function's lookup table can show: `prefix[b]` counts the bins
// below b with non-zero opacity (bins of width 1 / scale from lo, as R_M's lookup reads them).
struct VisibleBins {
  float lo = 0, scale = 0;
  std::vector<uint32_t> prefix;  // size bins + 1
  // Whether a sample whose interpolated value lies in [vlo, vhi] can have opacity > 0 (the
  // lookup interpolates between a bin and the next, so one bin more is checked).
  bool CanBeVisible(float vlo, float vhi) const {
    // floor, then clamp to the bins; clamped first, so truncation is the floor.
    const int last = static_cast<int>(prefix.size()) - 2;
    const float top = static_cast<float>(last);
    const int b0 = static_cast<int>(std::clamp((vlo - lo) * scale, 0.0f, top));
    const int b1 = std::min(static_cast<int>(std::clamp((vhi - lo) * scale, 0.0f, top)) + 1, last);
    return prefix[b1 + 1] > prefix[b0];
  }
};

// One bit per voxel cell (i, j, k), the trilinear footprint of every sample whose clamped
// coordinate floors to it (voxels i..i+1, j..j+1, k..k+1, clamped at the far faces): set when
// the footprint's value range can be visible. R_M interpolates a sample only where it is set;
// a clear bit means the sample's opacity is 0, so skipping it changes no bit.
class VoxelOccupancy {
 public:
  VoxelOccupancy() = default;
  // Bits of voxel cells in empty macro cells (`emptyCell`, per cell of `grid`) stay clear.
  VoxelOccupancy(const Volume& volume, const MacroCellGrid& grid,
                 const std::vector<uint8_t>& emptyCell, const VisibleBins& bins);
  bool Test(int i, int j, int k) const {
    const size_t word = (static_cast<size_t>(k) * ny_ + j) * rowWords_ + (i >> 6);
    return (bits_[word] >> (i & 63)) & 1;
  }
  size_t ByteSize() const { return bits_.size() * sizeof(uint64_t); }
  // The bits as Test() reads them: bit i & 63 of word (k ny + j) rowWords() + (i >> 6).
  const uint64_t* words() const { return bits_.data(); }
  size_t rowWords() const { return rowWords_; }

 private:
  size_t ny_ = 0, rowWords_ = 0;
  std::vector<uint64_t> bits_;  // rows of rowWords_ words, rows y-major within z
};

std::vector<uint8_t> EmptyCellDistances(const std::array<int, 3>& cells,
                                        const std::vector<uint8_t>& empty);

}  // namespace vol
