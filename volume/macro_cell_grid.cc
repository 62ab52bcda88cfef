#include "volume/macro_cell_grid.h"

#include <algorithm>

#include <tbb/parallel_for.h>

namespace vol {

MacroCellGrid::MacroCellGrid(const Volume& volume) {
  const auto& d = volume.dims();
  for (int i = 0; i < 3; ++i) cells_[i] = (d[i] + kSize - 1) / kSize;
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

}  // namespace vol
