#include "volume/volume.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

namespace vol {

const char* ScalarTypeName(ScalarType t) {
  switch (t) {
    case ScalarType::kUInt8:
      return "uint8";
    case ScalarType::kInt16:
      return "int16";
    case ScalarType::kUInt16:
      return "uint16";
    case ScalarType::kFloat32:
      return "float32";
  }
  return "?";
}

size_t ScalarSize(ScalarType t) {
  switch (t) {
    case ScalarType::kUInt8:
      return 1;
    case ScalarType::kInt16:
    case ScalarType::kUInt16:
      return 2;
    case ScalarType::kFloat32:
      return 4;
  }
  return 1;
}

Affine3 VolumeGeometry::WorldFromVoxel() const {
  Affine3 a;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a.linear.m[r][c] = direction.m[r][c] * spacing[c];
  a.offset = origin;
  return a;
}

double VolumeGeometry::ShearDegrees() const {
  double worst = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = a + 1; b < 3; ++b) {
      Vec3 u = ibr::Normalize(direction.Column(a)), v = ibr::Normalize(direction.Column(b));
      double cosine = std::clamp(ibr::Dot(u, v), -1.0, 1.0);
      worst = std::max(worst, std::abs(90.0 - std::acos(cosine) * 180.0 / 3.14159265358979323846));
    }
  return worst;
}

Affine3 VolumeGeometry::VoxelFromWorld() const {
  Affine3 w = WorldFromVoxel();
  Affine3 a;
  if (!ibr::Invert(w.linear, &a.linear)) a.linear = Mat3::Identity();
  a.offset = -(a.linear * origin);
  return a;
}

Box3 VolumeGeometry::WorldBounds() const {
  Affine3 w = WorldFromVoxel();
  Box3 b;
  for (int c = 0; c < 8; ++c) {
    Vec3 p{(c & 1) ? dims[0] - 0.5 : -0.5, (c & 2) ? dims[1] - 0.5 : -0.5,
           (c & 4) ? dims[2] - 0.5 : -0.5};
    b.Extend(w(p));
  }
  return b;
}

size_t PhysicalMemoryBytes() {
  long pages = sysconf(_SC_PHYS_PAGES);
  long pageSize = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || pageSize <= 0) return size_t{1} << 34;
  return static_cast<size_t>(pages) * static_cast<size_t>(pageSize);
}

ibr::Status ValidateGeometry(const VolumeGeometry& g, ScalarType type, size_t maxBytes) {
  using ibr::Status;
  using ibr::StatusCode;
  for (int i = 0; i < 3; ++i) {
    if (g.dims[i] < 1)
      return Status(StatusCode::kInvalidArgument,
                    "volume dimension " + std::to_string(i) + " is " + std::to_string(g.dims[i]));
    if (!(g.spacing[i] > 0) || !std::isfinite(g.spacing[i]))
      return Status(StatusCode::kInvalidArgument, "volume spacing must be positive and finite");
    if (!std::isfinite(g.origin[i]))
      return Status(StatusCode::kInvalidArgument, "volume origin is not finite");
  }
  Mat3 inv;
  if (!ibr::Invert(g.direction, &inv))
    return Status(StatusCode::kInvalidArgument, "volume direction matrix is singular");
  // Overflow-safe byte count.
  unsigned __int128 bytes =
      static_cast<unsigned __int128>(g.dims[0]) * g.dims[1] * g.dims[2] * ScalarSize(type);
  size_t limit = maxBytes ? maxBytes : PhysicalMemoryBytes();
  if (bytes > limit)
    return Status(StatusCode::kTooLarge,
                  "volume " + std::to_string(g.dims[0]) + "x" + std::to_string(g.dims[1]) + "x" +
                      std::to_string(g.dims[2]) + " of " + ScalarTypeName(type) + " needs " +
                      std::to_string(static_cast<double>(bytes) / (1 << 30)) +
                      " GiB, more than the " + std::to_string(double(limit) / (1 << 30)) +
                      " GiB of memory");
  return Status::Ok();
}

ibr::StatusOr<Volume> Volume::Allocate(const VolumeGeometry& g, ScalarType type) {
  IBR_RETURN_IF_ERROR(ValidateGeometry(g, type));
  size_t bytes = g.VoxelCount() * ScalarSize(type);
  // calloc: large blocks come zeroed from the kernel, so untouched pages cost nothing.
  void* data = std::calloc(bytes, 1);
  if (!data)
    return ibr::Status(ibr::StatusCode::kTooLarge,
                       "cannot allocate " + std::to_string(bytes) + " bytes for the volume");
  return Wrap(g, type, std::shared_ptr<void>(data, std::free), data);
}

Volume Volume::Wrap(const VolumeGeometry& g, ScalarType type, std::shared_ptr<void> owner,
                    void* data) {
  Volume v;
  v.geometry_ = g;
  v.type_ = type;
  v.owner_ = std::move(owner);
  v.data_ = data;
  return v;
}

double Volume::At(int i, int j, int k) const {
  size_t idx = (static_cast<size_t>(k) * dims()[1] + j) * dims()[0] + i;
  return DispatchScalar(type_, data_, [&](auto* p) { return static_cast<double>(p[idx]); });
}

void Volume::Set(int i, int j, int k, double v) {
  size_t idx = (static_cast<size_t>(k) * dims()[1] + j) * dims()[0] + i;
  DispatchScalar(type_, data_, [&](auto* p) {
    using T = std::remove_pointer_t<decltype(p)>;
    p[idx] = static_cast<T>(v);
  });
}

size_t Volume::UpdateRange() {
  const size_t n = VoxelCount();
  size_t replaced = 0;
  struct Range {
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
    size_t nonFinite = 0;
  };
  auto join = [](Range a, const Range& b) {
    a.lo = std::min(a.lo, b.lo);
    a.hi = std::max(a.hi, b.hi);
    a.nonFinite += b.nonFinite;
    return a;
  };
  Range r = DispatchScalar(type_, data_, [&](auto* p) {
    return tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, n, 1 << 16), Range{},
        [&](const tbb::blocked_range<size_t>& br, Range acc) {
          for (size_t i = br.begin(); i != br.end(); ++i) {
            double v = static_cast<double>(p[i]);
            if (!std::isfinite(v)) {
              ++acc.nonFinite;
              continue;
            }
            acc.lo = std::min(acc.lo, v);
            acc.hi = std::max(acc.hi, v);
          }
          return acc;
        },
        join);
  });
  if (!(r.lo <= r.hi)) r.lo = r.hi = 0;  // no finite value at all
  if (r.nonFinite > 0 && type_ == ScalarType::kFloat32) {
    float* p = data<float>();
    const float lo = static_cast<float>(r.lo), hi = static_cast<float>(r.hi);
    for (size_t i = 0; i < n; ++i) {
      if (std::isnan(p[i])) {
        p[i] = lo;
        ++replaced;
      } else if (std::isinf(p[i])) {
        p[i] = p[i] > 0 ? hi : lo;
        ++replaced;
      }
    }
  }
  min_ = r.lo;
  max_ = r.hi;
  return replaced;
}

uint64_t Volume::Fingerprint() const {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* p, size_t len) {
    const uint8_t* b = static_cast<const uint8_t*>(p);
    for (size_t i = 0; i < len; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  mix(&geometry_.dims, sizeof(geometry_.dims));
  mix(&geometry_.spacing, sizeof(geometry_.spacing));
  mix(&geometry_.origin, sizeof(geometry_.origin));
  mix(&geometry_.direction, sizeof(geometry_.direction));
  mix(&type_, sizeof(type_));
  // Sample at most ~1M evenly spaced bytes so large volumes stay quick to fingerprint.
  const size_t bytes = ByteSize();
  const size_t stride = std::max<size_t>(1, bytes / (1 << 20));
  const uint8_t* b = static_cast<const uint8_t*>(data_);
  for (size_t i = 0; i < bytes; i += stride) h = (h ^ b[i]) * 1099511628211ull;
  return h;
}

std::vector<uint64_t> Histogram(const Volume& v, int bins) {
  std::vector<uint64_t> counts(std::max(bins, 1), 0);
  const double lo = v.minValue(), span = v.maxValue() - v.minValue();
  const double scale = span > 0 ? (counts.size() - 1e-9) / span : 0;
  DispatchScalar(v.type(), const_cast<void*>(v.raw()), [&](const auto* data) {
    for (size_t i = 0, n = v.VoxelCount(); i < n; ++i) {
      const double x = (static_cast<double>(data[i]) - lo) * scale;
      ++counts[std::clamp(static_cast<size_t>(x > 0 ? x : 0), size_t{0}, counts.size() - 1)];
    }
  });
  return counts;
}

}  // namespace vol
