#include "volume/macro_cell_grid.h"

#include <algorithm>

#include <tbb/parallel_for.h>

namespace vol {

MacroCellGrid::MacroCellGrid(const Volume& volume) {
  const auto& d = volume.dims();
  dims_ = {d[0], d[1], d[2]};
  for (int i = 0; i < 3; ++i) cells_[i] = (d[i] + kSize - 1) / kSize;
  for (int a = 0; a < 3; ++a)
    for (int c = 0; c < cells_[a]; ++c) {
      hiFaces_[a].push_back(CellHi(a, c));
      loFaces_[a].push_back(CellLo(c));
    }
  const size_t n = static_cast<size_t>(cells_[0]) * cells_[1] * cells_[2];
  min_.resize(n);
  max_.resize(n);
  DispatchScalar(volume.type(), const_cast<void*>(volume.raw()), [&](const auto* data) {
    const size_t sy = d[0], sz = static_cast<size_t>(d[0]) * d[1];
    tbb::parallel_for(0, cells_[2], [&](int cz) {
      for (int cy = 0; cy < cells_[1]; ++cy)
        for (int cx = 0; cx < cells_[0]; ++cx) {
          float lo = 3.4e38f, hi = -3.4e38f;
          const int z1 = std::min(d[2] - 1, cz * kSize + kSize);
          const int y1 = std::min(d[1] - 1, cy * kSize + kSize);
          const int x1 = std::min(d[0] - 1, cx * kSize + kSize);
          for (int z = cz * kSize; z <= z1; ++z)
            for (int y = cy * kSize; y <= y1; ++y) {
              const auto* row = data + z * sz + y * sy;
              for (int x = cx * kSize; x <= x1; ++x) {
                float v = static_cast<float>(row[x]);
                lo = std::min(lo, v);
                hi = std::max(hi, v);
              }
            }
          size_t c = (static_cast<size_t>(cz) * cells_[1] + cy) * cells_[0] + cx;
          min_[c] = lo;
          max_[c] = hi;
        }
    });
  });
}

VoxelOccupancy::VoxelOccupancy(const Volume& volume, const MacroCellGrid& grid,
                               const std::vector<uint8_t>& emptyCell, const VisibleBins& bins) {
  const auto& d = volume.dims();
  const auto& cells = grid.cells();
  constexpr int kS = MacroCellGrid::kSize;
  ny_ = d[1];
  rowWords_ = (static_cast<size_t>(d[0]) + 63) / 64;
  bits_.assign(rowWords_ * d[1] * d[2], 0);
  DispatchScalar(volume.type(), const_cast<void*>(volume.raw()), [&](const auto* data) {
    using T = std::remove_cv_t<std::remove_pointer_t<decltype(data)>>;
    const size_t sy = d[0], sz = static_cast<size_t>(d[0]) * d[1];
    tbb::parallel_for(0, d[2], [&](int k) {
      const int k1 = std::min(k + 1, d[2] - 1);
      for (int j = 0; j < d[1]; ++j) {
        const int j1 = std::min(j + 1, d[1] - 1);
        const T* rows[4] = {data + k * sz + j * sy, data + k * sz + j1 * sy,
                            data + k1 * sz + j * sy, data + k1 * sz + j1 * sy};
        uint64_t* row = &bits_[(static_cast<size_t>(k) * d[1] + j) * rowWords_];
        const uint8_t* cellRow =
            &emptyCell[(static_cast<size_t>(k / kS) * cells[1] + j / kS) * cells[0]];
        // A voxel cell in an empty macro cell stays clear: its footprint lies in that cell.
        for (int c = 0; c < cells[0]; ++c) {
          if (cellRow[c]) continue;
          for (int i = c * kS; i < std::min(d[0], c * kS + kS); ++i) {
            const int i1 = std::min(i + 1, d[0] - 1);
            float lo = static_cast<float>(rows[0][i]), hi = lo;
            for (int r = 0; r < 4; ++r)
              for (const int x : {i, i1}) {
                const float v = static_cast<float>(rows[r][x]);
                lo = std::min(lo, v), hi = std::max(hi, v);
              }
            if (bins.CanBeVisible(lo, hi)) row[i >> 6] |= uint64_t{1} << (i & 63);
          }
        }
      }
    });
  });
}

namespace {

// One chamfer pass: each cell takes min(itself, neighbour + 1) over the 13 neighbours that come
// before it in the pass's order (sign +1: raster order, -1: reversed).
void ChamferPass(const std::array<int, 3>& n, int sign, std::vector<uint8_t>* dist) {
  const int nx = n[0], ny = n[1], nz = n[2];
  auto at = [&](int x, int y, int z) -> uint8_t& {
    return (*dist)[(static_cast<size_t>(z) * ny + y) * nx + x];
  };
  for (int zi = 0; zi < nz; ++zi)
    for (int yi = 0; yi < ny; ++yi)
      for (int xi = 0; xi < nx; ++xi) {
        const int x = sign > 0 ? xi : nx - 1 - xi, y = sign > 0 ? yi : ny - 1 - yi,
                  z = sign > 0 ? zi : nz - 1 - zi;
        uint8_t& d = at(x, y, z);
        if (d == 0) continue;
        int best = d;
        for (int dz = -1; dz <= 0; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              if (dz == 0 && (dy > 0 || (dy == 0 && dx >= 0))) continue;  // not before
              const int qx = x + sign * dx, qy = y + sign * dy, qz = z + sign * dz;
              if (qx < 0 || qy < 0 || qz < 0 || qx >= nx || qy >= ny || qz >= nz) continue;
              best = std::min(best, at(qx, qy, qz) + 1);
            }
        d = static_cast<uint8_t>(best);
      }
}

}  // namespace

std::vector<uint8_t> EmptyCellDistances(const std::array<int, 3>& cells,
                                        const std::vector<uint8_t>& empty) {
  std::vector<uint8_t> dist(empty.size());
  for (size_t c = 0; c < empty.size(); ++c) dist[c] = empty[c] ? 255 : 0;
  ChamferPass(cells, +1, &dist);
  ChamferPass(cells, -1, &dist);
  return dist;
}

}  // namespace vol
