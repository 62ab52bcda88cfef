#include "volume/entry_depths.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

namespace vol {

EntryDepths::EntryDepths(const MacroCellGrid& grid, const std::vector<uint8_t>& cellLeap,
                         const Affine3& worldFromVoxel)
    : worldFromVoxel_(worldFromVoxel) {
  const auto& n = grid.cells();
  auto empty = [&](int cx, int cy, int cz) {
    if (cx < 0 || cy < 0 || cz < 0 || cx >= n[0] || cy >= n[1] || cz >= n[2]) return true;
    return cellLeap[(static_cast<size_t>(cz) * n[1] + cy) * n[0] + cx] != 0;
  };
  // A cell's extent as the walk assigns samples to it, grown by half a voxel.
  auto lo = [&](int c) { return static_cast<float>(grid.CellLo(c) - 0.5); };
  auto hi = [&](int a, int c) { return static_cast<float>(grid.CellHi(a, c) + 0.5); };
  for (int cz = 0; cz < n[2]; ++cz)
    for (int cy = 0; cy < n[1]; ++cy)
      for (int cx = 0; cx < n[0]; ++cx) {
        if (empty(cx, cy, cz)) continue;
        if (!empty(cx - 1, cy, cz) && !empty(cx + 1, cy, cz) && !empty(cx, cy - 1, cz) &&
            !empty(cx, cy + 1, cz) && !empty(cx, cy, cz - 1) && !empty(cx, cy, cz + 1))
          continue;  // behind its neighbours from every camera outside them
        boxes_.push_back({{lo(cx), lo(cy), lo(cz)}, {hi(0, cx), hi(1, cy), hi(2, cz)}});
      }
}

// The box's pixels and nearest depth; false when it reaches the camera's plane. A box wholly
// behind the camera gets an empty rectangle.
bool EntryDepths::Project(const ibr::Camera& camera, const Box& box, Rect* rect) const {
  const Vec3 eye = camera.eye(), f = camera.forward(), r = camera.right(), u = camera.up();
  const double W = camera.width(), H = camera.height();
  double zMin = std::numeric_limits<double>::infinity(), zMax = -zMin;
  double xMin = zMin, xMax = -zMin, yMin = zMin, yMax = -zMin;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 v =
        worldFromVoxel_(Vec3(corner & 1 ? box.hi[0] : box.lo[0], corner & 2 ? box.hi[1] : box.lo[1],
                             corner & 4 ? box.hi[2] : box.lo[2])) -
        eye;
    const double z = ibr::Dot(v, f);
    zMin = std::min(zMin, z), zMax = std::max(zMax, z);
    if (!(z > 0)) continue;
    const double px = (ibr::Dot(v, r) / (z * camera.tanHalfFovX()) + 1.0) * 0.5 * W;
    const double py = (1.0 - ibr::Dot(v, u) / (z * camera.tanHalfFovY())) * 0.5 * H;
    xMin = std::min(xMin, px), xMax = std::max(xMax, px);
    yMin = std::min(yMin, py), yMax = std::max(yMax, py);
  }
  *rect = {1, 0, 1, 0, 0.0f};
  if (zMax < 0) return true;                // behind the camera: no ray reaches it
  if (!(zMin > 1e-6 * zMax)) return false;  // at the camera's plane: no bounded rectangle
  // Pixel x's centre x + 0.5 inside [xMin, xMax], with a pixel to spare either side.
  auto first = [](double v, double n) {
    return static_cast<int>(std::clamp(std::floor(v - 1.5), 0.0, n));
  };
  auto last = [](double v, double n) {
    return static_cast<int>(std::clamp(std::ceil(v + 0.5), -1.0, n - 1));
  };
  float depth = static_cast<float>(zMin);
  if (depth > zMin) depth = std::nextafter(depth, 0.0f);
  *rect = {first(xMin, W), last(xMax, W), first(yMin, H), last(yMax, H), depth};
  return true;
}

bool EntryDepths::Raster(const ibr::Camera& camera, std::vector<float>* depths) const {
  if (boxes_.empty()) return false;
  std::vector<Rect> rects(boxes_.size());
  std::atomic<bool> bounded{true};
  tbb::parallel_for(tbb::blocked_range<size_t>(0, boxes_.size(), 1024),
                    [&](const tbb::blocked_range<size_t>& range) {
                      for (size_t b = range.begin(); b != range.end(); ++b)
                        if (!Project(camera, boxes_[b], &rects[b])) bounded = false;
                    });
  if (!bounded) return false;
  const int W = camera.width(), H = camera.height();
  depths->assign(static_cast<size_t>(W) * H, std::numeric_limits<float>::infinity());
  constexpr int kBand = 16;  // rows per task; the nearest depth does not depend on the order
  tbb::parallel_for(tbb::blocked_range<int>(0, (H + kBand - 1) / kBand),
                    [&](const tbb::blocked_range<int>& bands) {
                      const int y0 = bands.begin() * kBand;
                      const int y1 = std::min(H, bands.end() * kBand) - 1;
                      for (const Rect& q : rects) {
                        const int ya = std::max(q.y0, y0), yb = std::min(q.y1, y1);
                        for (int y = ya; y <= yb; ++y) {
                          float* row = depths->data() + static_cast<size_t>(y) * W;
                          for (int x = q.x0; x <= q.x1; ++x) row[x] = std::min(row[x], q.depth);
                        }
                      }
                    });
  return true;
}

}  // namespace vol
