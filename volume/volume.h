// The Volume: a 3D scalar grid in LPS patient space (millimetres), with its geometry.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ibr/status.h"
#include "ibr/vec.h"

namespace vol {

using ibr::Affine3;
using ibr::Box3;
using ibr::Mat3;
using ibr::Vec3;

// Scalar types R_M samples natively; loaders convert everything else (docs/volumes.md).
enum class ScalarType : uint8_t { kUInt8, kInt16, kUInt16, kFloat32 };
const char* ScalarTypeName(ScalarType t);
size_t ScalarSize(ScalarType t);

// Voxel i sits at world point origin + direction * (spacing .* i); its cell is [i-0.5, i+0.5].
struct VolumeGeometry {
  std::array<int, 3> dims{1, 1, 1};
  Vec3 spacing{1, 1, 1};
  Vec3 origin{0, 0, 0};
  // Columns: the world directions of the voxel axes, unit length; orthonormal but for a DICOM
  // series scanned with a gantry tilt, whose third axis follows the table (a sheared grid).
  Mat3 direction;

  Affine3 WorldFromVoxel() const;
  // The largest departure from a right angle between two voxel axes, degrees (0: not sheared).
  double ShearDegrees() const;
  Affine3 VoxelFromWorld() const;
  // World box of the grid's cells, [-0.5, n-0.5] per axis: the scene's bounding volume.
  Box3 WorldBounds() const;
  size_t VoxelCount() const {
    return static_cast<size_t>(dims[0]) * static_cast<size_t>(dims[1]) * dims[2];
  }
};

// Fails kInvalidArgument on non-positive/non-finite spacing or a singular direction, kTooLarge when
// the voxel count overflows or the bytes exceed `maxBytes` (0: the machine's physical memory).
ibr::Status ValidateGeometry(const VolumeGeometry& g, ScalarType type, size_t maxBytes = 0);
size_t PhysicalMemoryBytes();

// Owns (or shares) its voxel buffer. Copying a Volume shares the buffer; voxels are never
// duplicated after loading (issue 2 item 11).
class Volume {
 public:
  // Zero-filled storage. Fails as ValidateGeometry does.
  static ibr::StatusOr<Volume> Allocate(const VolumeGeometry& g, ScalarType type);
  // Wraps a buffer that `owner` keeps alive (an ITK image, a VTK array, ...).
  static Volume Wrap(const VolumeGeometry& g, ScalarType type, std::shared_ptr<void> owner,
                     void* data);

  const VolumeGeometry& geometry() const { return geometry_; }
  const std::array<int, 3>& dims() const { return geometry_.dims; }
  ScalarType type() const { return type_; }
  size_t VoxelCount() const { return geometry_.VoxelCount(); }
  size_t ByteSize() const { return VoxelCount() * ScalarSize(type_); }

  void* raw() { return data_; }
  const void* raw() const { return data_; }
  template <typename T>
  T* data() {
    return static_cast<T*>(data_);
  }
  template <typename T>
  const T* data() const {
    return static_cast<const T*>(data_);
  }

  // Value of voxel (i, j, k) as double, for tests and tools (not for the renderer's hot loop).
  double At(int i, int j, int k) const;
  void Set(int i, int j, int k, double v);

  // Scalar range, computed by UpdateRange(); float data is first cleaned of NaN/Inf.
  double minValue() const { return min_; }
  double maxValue() const { return max_; }
  // Recomputes the range. For float data, replaces NaN with the lowest finite value and +/-Inf
  // with the highest/lowest finite value (docs/volumes.md); returns how many were replaced.
  size_t UpdateRange();

  // A short fingerprint of geometry and voxels (FNV-1a), to tie frames to their volume.
  uint64_t Fingerprint() const;

 private:
  VolumeGeometry geometry_;
  ScalarType type_ = ScalarType::kUInt8;
  std::shared_ptr<void> owner_;
  void* data_ = nullptr;
  double min_ = 0, max_ = 0;
};

// Calls f(T* data) with the buffer typed as its scalar type.
template <typename F>
decltype(auto) DispatchScalar(ScalarType t, void* data, F&& f) {
  switch (t) {
    case ScalarType::kUInt8:
      return f(static_cast<uint8_t*>(data));
    case ScalarType::kInt16:
      return f(static_cast<int16_t*>(data));
    case ScalarType::kUInt16:
      return f(static_cast<uint16_t*>(data));
    case ScalarType::kFloat32:
      break;
  }
  return f(static_cast<float*>(data));
}

// Voxel counts in `bins` equal bins over [minValue, maxValue] (the GUI's transfer-function
// editor); one bin holds everything when the volume is constant.
std::vector<uint64_t> Histogram(const Volume& v, int bins);

}  // namespace vol
