// Where each ray of a frame can first meet a non-empty macro cell (docs/renderer.md, "Entry
// depths"): the boxes of the non-empty cells a ray can enter first, projected into the image.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "ibr/camera.h"
#include "ibr/vec.h"
#include "volume/macro_cell_grid.h"

namespace vol {

class EntryDepths {
 public:
  // `cellLeap` as RayCaster keeps it (0: non-empty). The boxes kept are the non-empty cells
  // beside an empty cell or the grid's faces: from a camera outside every non-empty cell a ray
  // crosses such a cell's face before any other non-empty cell.
  EntryDepths(const MacroCellGrid& grid, const std::vector<uint8_t>& cellLeap,
              const Affine3& worldFromVoxel);

  // For each pixel of `camera`'s image (row-major), a camera depth at or before every point
  // where the ray through the pixel's centre is inside a kept box, +infinity where it meets
  // none: each box over the pixels of its corners' bounding rectangle (grown by a pixel), at its
  // nearest corner's depth, boxes grown by half a voxel. False (`depths` untouched) when a box
  // reaches the camera's plane, or there are none: rays then start as before.
  bool Raster(const ibr::Camera& camera, std::vector<float>* depths) const;

  size_t BoxCount() const { return boxes_.size(); }
  size_t ByteSize() const { return boxes_.size() * sizeof(Box); }

 private:
  struct Box {
    float lo[3], hi[3];  // voxel space, grown by half a voxel
  };
  struct Rect {
    int x0, x1, y0, y1;  // pixels, inclusive; empty when x0 > x1
    float depth;
  };
  bool Project(const ibr::Camera& camera, const Box& box, Rect* rect) const;

  std::vector<Box> boxes_;
  Affine3 worldFromVoxel_;
};

}  // namespace vol
